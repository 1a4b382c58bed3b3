// gf::dem walls: infinite planes, finite rectangles and triangle meshes (one- or two-sided)
// with prescribed translation (docs/theory/contact.md §1.8; gate laws of
// docs/collapse.md §5). Particle–wall contacts use the contact kernel
// with R* = r_i, m* = m_i and the lever arm r_i − δ_n/2 (LIGGGHTS 3.8).
#pragma once

#include <vector>

#include "grainflow/core/vec3.hpp"
#include "grainflow/dem/stl_reader.hpp"

namespace gf::dem {

using core::Vec3;

// Prescribed translation of a wall: displacement d(t) from its initial
// position and velocity d'(t).
//  none:      d = 0;
//  constant:  d = v t;
//  piecewise: on segment k (t_start[k] <= t < t_start[k+1]) with τ = t − t_start[k]:
//             d(t) = Σ_m coeffs[k][m] τ^m (Vec3 coefficients), d'(t) its derivative.
//             The first segment starts at t = 0; before it d = 0. Continuity
//             between segments is the caller's choice (the gate laws of
//             docs/collapse.md §5 are continuous in position).
struct WallMotion {
  enum class Kind { none, constant_velocity, piecewise_polynomial };
  struct Segment {
    double t_start = 0.0;        // [s]
    std::vector<Vec3> coeffs;    // coeffs[m] [m/s^m]
  };
  Kind kind = Kind::none;
  Vec3 velocity;                 // constant_velocity [m/s]
  std::vector<Segment> segments; // piecewise_polynomial

  static WallMotion fixed() { return {}; }
  static WallMotion constant(const Vec3& v) {
    WallMotion m;
    m.kind = Kind::constant_velocity;
    m.velocity = v;
    return m;
  }
  // Checks: at least one segment, first t_start = 0, strictly increasing, ≥ 1
  // coefficient each (InputError with key `walls[..].motion`).
  static WallMotion piecewise(std::vector<Segment> segments);

  Vec3 displacement(double t) const;  // [m]
  Vec3 velocity_at(double t) const;   // [m/s]
};

struct Wall {
  enum class Shape { plane, rectangle, mesh };
  Shape shape = Shape::plane;
  Vec3 point;        // plane: a point on it; rectangle: the corner `origin` [m] (at t = 0)
  Vec3 normal;       // unit normal; a one-sided wall acts on the side it points to
  Vec3 edge_a, edge_b;  // rectangle edges from the origin [m], perpendicular
  int type = 0;      // material type
  bool two_sided = false;  // planes are one-sided
  // Mesh (at t = 0): triangles, their unit normals (right-hand rule; a
  // one-sided mesh acts on the side they point to) and the bounding box [m].
  std::vector<Triangle> tris;
  std::vector<Vec3> tri_n;
  Vec3 box_lo, box_hi;
  WallMotion motion;
  // Current translation (set by the solver from the motion at each step).
  Vec3 offset;       // [m]
  Vec3 vel;          // [m/s]
};

// Contact geometry of a particle (centre x, radius r) with wall w at its
// current offset: returns true when the particle is within `reach` of the
// wall surface (reach = r for a contact, r + skin for the neighbour list);
// n: unit normal from the wall to the centre, dist: centre–surface distance.
// Planes and rectangles only.
bool wall_distance(const Wall& w, const Vec3& x, double& dist, Vec3& n);

// Closest point of triangle (a, b, c) to p, returned relative to a (so that a
// point of the triangle is a + q). Region: 0 face (closed: the projection of
// p lies in the triangle or on its boundary), 1..3 vertex a, b, c, 4..6 edge
// ab, bc, ca (open edges). Ericson-style Voronoi-region classification with
// the closed face tested first, so coplanar neighbours classify a point on
// their shared edge identically (face) and give bitwise the same distance.
// rel = p − a, e1 = b − a, e2 = c − a.
int closest_on_triangle(const Vec3& rel, const Vec3& e1, const Vec3& e2, Vec3& q);

// One contact of a sphere with a mesh wall.
struct MeshContact {
  Vec3 n;       // unit normal from the mesh to the centre
  double dist;  // centre–surface distance [m]
  Vec3 p;       // closest point in the mesh frame (t = 0 position) [m]
  int tri;      // triangle index
  int region;   // closest_on_triangle region (0: face)
};

// Contacts of a sphere (centre x) with the candidate triangles cand[0..n_cand)
// of mesh w at its current offset, within `reach` (r for a contact). One-sided
// meshes ignore triangles whose plane has the centre on its back side (h < 0).
// No double counting: contacts with the same closest point (within tol [m])
// are merged (a face contact preferred, then the lowest triangle index); the
// rest are ordered by distance (then triangle index) and a contact whose
// point lies on or behind the tangent plane (point p_b, normal n_b) of a
// closer kept one, (p − p_b)·n_b ≤ tol, is dropped. So a flat or convex
// patch gives one contact at its closest point (LIGGGHTS keeps both face
// contacts at a convex ridge; here only the closer), and each face of a
// concave corner gives its own. out must hold n_cand entries; returns the
// number of contacts, nearest first.
int mesh_contacts(const Wall& w, const int* cand, int n_cand, const Vec3& x, double reach, double tol,
                  MeshContact* out);

}  // namespace gf::dem
