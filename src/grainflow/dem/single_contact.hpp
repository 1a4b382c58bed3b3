// One contact outside the solver, for tests and Python (STYLE.md §1.2): the
// same kernel as DemSolver's loops (contact_kernel in rolling_kernel.hpp), for
// two spheres or a sphere and a plane wall, given their states and the
// contact's history. docs/theory/contact.md §1.1–§1.8.
#pragma once

#include "grainflow/dem/materials.hpp"
#include "grainflow/dem/rolling_kernel.hpp"

namespace gf::dem {

struct SphereState {
  Vec3 x;             // centre [m]
  Vec3 v;             // velocity [m/s]
  Vec3 omega;         // angular velocity [1/s]
  double radius = 0;  // [m]
  double mass = 0;    // [kg]
  int type = 0;       // material type
};

struct SingleContact {
  bool touching = false;  // δ_n > 0 (otherwise forces are zero and the history is reset)
  double delta_n = 0;     // overlap [m]
  Vec3 n;                 // unit normal from j (or the wall) to i
  double F_n = 0;         // signed normal force [N]
  Vec3 F_i;               // force on i [N] (j gets −F_i)
  Vec3 T_i, T_j;          // torques on i and j [N m] (T_j = 0 for a wall)
  Vec3 xi;                // tangential history after the evaluation [m]
  Vec3 M;                 // rolling history after the evaluation [N m]
};

// i, j: the two spheres (the caller orders them; the solver uses the lower
// global id as i). xi, M: the contact's history before the step; update:
// advance it (false as in the set-up evaluation).
SingleContact sphere_sphere_contact(const Materials& mat, const ContactOptions& opt, const SphereState& i,
                                    const SphereState& j, const Vec3& xi, const Vec3& M, double dt, bool update);

// Plane through `point` with unit `normal` (one-sided: acts on the side the
// normal points to), of material `wall_type`, moving with `wall_velocity`.
SingleContact sphere_plane_contact(const Materials& mat, const ContactOptions& opt, const SphereState& i,
                                   const Vec3& point, const Vec3& normal, int wall_type, const Vec3& wall_velocity,
                                   const Vec3& xi, const Vec3& M, double dt, bool update);

}  // namespace gf::dem
