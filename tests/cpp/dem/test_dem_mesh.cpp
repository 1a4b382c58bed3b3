// Triangle-mesh walls: STL round trip and malformed input; a flat
// two-triangle square against the equivalent rectangle wall (resting, on the
// shared diagonal, rolling across it); restitution off mesh faces and a
// shared vertex; edge, vertex and ridge contacts against the Hertz force at
// the closest point; one- and two-sided meshes; a moving gate against a
// rectangle gate with the same law.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "dem_test_util.hpp"
#include "grainflow/core/bytes.hpp"
#include "grainflow/core/error.hpp"
#include "grainflow/dem/stl_reader.hpp"

#include <unistd.h>

namespace gf::dem::test {
namespace {

std::string tmp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gf_mesh_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}

// Tetrahedron with coordinates exactly representable in float32.
std::vector<Triangle> tetra() {
  const Vec3 a{0, 0, 0}, b{0.25, 0, 0}, c{0, 0.5, 0}, d{0, 0, -1.5};
  return {{{a, c, b}}, {{a, b, d}}, {{a, d, c}}, {{b, c, d}}};
}

void expect_same(const std::vector<Triangle>& got, const std::vector<Triangle>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < got.size(); ++k)
    for (int v = 0; v < 3; ++v) EXPECT_TRUE(got[k].v[v] == want[k].v[v]) << "triangle " << k << " vertex " << v;
}

TEST(DemMeshStl, AsciiAndBinaryRoundTrip) {
  const auto t = tetra();
  const std::string fa = tmp_path("a.stl"), fb = tmp_path("b.stl");
  write_stl_ascii(fa, t);
  write_stl_binary(fb, t);
  expect_same(read_stl(fa), t);  // 17 significant digits: exact
  expect_same(read_stl(fb), t);  // float32-representable coordinates: exact
  // Scale and translation: x_m = s x + t (0.5 and 1 are exact in binary).
  StlOptions o;
  o.scale = 0.5;
  o.translate = {1, 0, 0};
  const auto s = read_stl(fb, o);
  EXPECT_TRUE(s[3].v[2] == (Vec3{1, 0, -0.75}));
  EXPECT_NE(error_of([&] { read_stl(fa, StlOptions{0.0, {}}); }).find("walls.scale"), std::string::npos);
  std::filesystem::remove(fa);
  std::filesystem::remove(fb);
}

TEST(DemMeshStl, MalformedInputNamesFileAndLineOrRecord) {
  const std::string f = tmp_path("bad.stl");
  auto write = [&](const std::string& text) { std::ofstream(f, std::ios::binary) << text; };
  write("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0\n");
  std::string m = error_of([&] { read_stl(f); });
  EXPECT_NE(m.find(f), std::string::npos) << m;
  EXPECT_NE(m.find("line 5"), std::string::npos) << m;
  write("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 0 0\n"
        "  endloop\n endfacet\nendsolid x\n");
  m = error_of([&] { read_stl(f); });
  EXPECT_NE(m.find("degenerate"), std::string::npos) << m;
  EXPECT_NE(m.find("line 8"), std::string::npos) << m;
  write("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
        "  endloop\n endfacet\n");
  m = error_of([&] { read_stl(f); });
  EXPECT_NE(m.find("end of file"), std::string::npos) << m;
  // Binary: second record collinear.
  auto t = tetra();
  t[1].v[2] = 2.0 * t[1].v[1];
  write_stl_binary(f, t);
  m = error_of([&] { read_stl(f); });
  EXPECT_NE(m.find("record 1"), std::string::npos) << m;
  EXPECT_NE(m.find("degenerate"), std::string::npos) << m;
  // Truncated binary (not ASCII either).
  write_stl_binary(f, tetra());
  std::filesystem::resize_file(f, 84 + 50 * 4 - 7);
  m = error_of([&] { read_stl(f); });
  EXPECT_NE(m.find("neither ASCII"), std::string::npos) << m;
  EXPECT_NE(error_of([&] { read_stl(f + ".missing"); }).find("cannot open"), std::string::npos);
  std::filesystem::remove(f);
}

TEST(DemMeshStl, CommittedFileReads) {
  const auto t = read_stl(std::string(GF_TEST_DATA_DIR) + "/stl/square_2tri.stl", StlOptions{1e-3, {}});
  ASSERT_EQ(t.size(), 2u);
  Vec3 n;
  ASSERT_TRUE(triangle_normal(t[0], n));
  EXPECT_TRUE(n == (Vec3{0, 0, 1}));
}

// --- solver helpers -------------------------------------------------------

DemConfig mesh_config(double dt, double e, double mu, double mu_r, RollingModel roll, bool gravity) {
  DemConfig c = make_config(dt, e, mu, mu_r, roll);
  c.materials = make_materials(e, mu, mu_r, 2);
  if (gravity) c.gravity = {0, 0, -9.81};
  return c;
}

// Square [0, L]² at z = 0 as two triangles sharing the diagonal (0,0)–(L,L),
// both starting at the origin (as the rectangle's corner).
std::vector<Triangle> square(double L, const Vec3& o = {}) {
  const Vec3 a{L, 0, 0}, b{0, L, 0};
  return {{{o, o + a, o + a + b}}, {{o, o + a + b, o + b}}};
}

struct Trace {
  std::vector<Vec3> f, T, x, w;
  std::vector<std::int64_t> contacts;
};

// Runs one sphere on wall `mesh` (true: two-triangle mesh; false: rectangle)
// and records force, torque, position and spin every step.
// Fine grid of n × n cells of the square, two triangles each (alternating
// diagonals, so vertices are shared by 4, 6 or 8 triangles).
std::vector<Triangle> fine_square(double L, int n) {
  std::vector<Triangle> t;
  const double h = L / n;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec3 a{i * h, j * h, 0}, b{(i + 1) * h, j * h, 0}, c{(i + 1) * h, (j + 1) * h, 0}, d{i * h, (j + 1) * h, 0};
      if ((i + j) % 2 == 0) {
        t.push_back({{a, b, c}});
        t.push_back({{a, c, d}});
      } else {
        t.push_back({{a, b, d}});
        t.push_back({{b, c, d}});
      }
    }
  return t;
}

Trace run_square(bool mesh, const Vec3& x0, const Vec3& v0, int steps, RollingModel roll,
                 WallMotion motion = {}, double L = 20 * kR, const Vec3& o = {}, int fine = 0,
                 std::int64_t* rebuilds = nullptr) {
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemSolver s(mesh_config(2e-7, 0.5, 0.4, 0.2, roll, true), decomp, comm);
  if (mesh && fine > 0)
    s.add_mesh_wall(fine_square(L, fine), 1, false, motion);
  else if (mesh)
    s.add_mesh_wall(square(L, o), 1, false, motion);
  else
    s.add_rect_wall(o, {L, 0, 0}, {0, L, 0}, 1, false, motion);
  s.particles().add(0, 0, kR, sphere_mass(kR), x0, v0, {});
  s.setup();
  Trace t;
  for (int k = 0; k < steps; ++k) {
    s.step();
    const auto& p = s.particles();
    t.f.push_back(p.f[0]);
    t.T.push_back(p.torque[0]);
    t.x.push_back(p.x[0]);
    t.w.push_back(p.omega[0]);
    t.contacts.push_back(s.contact_count());
  }
  if (rebuilds) *rebuilds = s.rebuild_count();
  return t;
}

double max_rel(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double scale = 0.0, d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    scale = std::max(scale, norm(b[k]));
    d = std::max(d, norm(a[k] - b[k]));
  }
  return scale > 0.0 ? d / scale : d;
}

void expect_same_trace(const Trace& m, const Trace& r, double tol) {
  ASSERT_EQ(m.f.size(), r.f.size());
  const double df = max_rel(m.f, r.f), dT = max_rel(m.T, r.T), dx = max_rel(m.x, r.x), dw = max_rel(m.w, r.w);
  std::printf("  mesh vs rectangle: max rel diff F %.3g, T %.3g, x %.3g, omega %.3g\n", df, dT, dx, dw);
  EXPECT_LE(df, tol);
  EXPECT_LE(dT, tol);
  EXPECT_LE(dx, tol);
  EXPECT_LE(dw, tol);
  EXPECT_EQ(m.contacts, r.contacts);
}

// Resting (dropped from a small gap, settles under gravity with e = 0.5):
// the face contacts of the mesh use the same arithmetic as the rectangle
// (corner-relative signed distance, same unit normal), so the histories are
// expected bitwise equal; 1e-14 is the target bound.
TEST(DemMesh, RestingOnSquareMatchesRectangle) {
  const double L = 20 * kR;
  for (const Vec3 x0 : {Vec3{0.7 * L, 0.3 * L, kR + 1e-7}, Vec3{0.5 * L, 0.5 * L, kR + 1e-7}}) {  // face, diagonal
    const Trace m = run_square(true, x0, {}, 20000, RollingModel::epsd2);
    const Trace r = run_square(false, x0, {}, 20000, RollingModel::epsd2);
    EXPECT_EQ(m.contacts.back(), 1);  // one contact on the diagonal, not two
    expect_same_trace(m, r, 1e-14);
  }
}

// Sliding then rolling across the diagonal (friction builds a tangential
// history that must survive the change of triangle): against the rectangle
// to 1e-12 (issue bound), with the crossing and continuous contact checked.
TEST(DemMesh, RollingAcrossDiagonalKeepsHistory) {
  const double L = 20 * kR;
  // Start at the static Hertz overlap under gravity, (m g / ((4/3) E* sqrt(r)))^(2/3), so that it stays in contact.
  const double E_eff = kE / (2.0 * (1.0 - kNu * kNu));
  const double d_eq = std::pow(sphere_mass(kR) * 9.81 / (4.0 / 3.0 * E_eff * std::sqrt(kR)), 2.0 / 3.0);
  const Vec3 x0{0.49 * L, 0.51 * L, kR - d_eq};
  const Vec3 v0{0.3, -0.3, 0};  // reaches y = x after ≈ 3e-4 m per axis, ≈ 1.2e-3 s (friction slows it)
  for (RollingModel roll : {RollingModel::none, RollingModel::epsd2}) {
    const Trace m = run_square(true, x0, v0, 15000, roll);
    const Trace r = run_square(false, x0, v0, 15000, roll);
    const Vec3 xe = m.x.back();
    EXPECT_LT(xe.y - xe.x, 0.0) << "the sphere did not cross the diagonal";
    int in_contact = 0;
    for (auto c : m.contacts) in_contact += c == 1;
    EXPECT_EQ(in_contact, static_cast<int>(m.contacts.size()));  // in contact throughout
    EXPECT_GT(norm(m.w.back()), 1.0);  // friction spun it up: the tangential history was active
    expect_same_trace(m, r, 1e-12);
  }
}

// Rolling over a 20 × 20 × 2 triangle mesh: crosses many edges and shared
// vertices and several list rebuilds (binned candidates refreshed); the
// vertices have z = 0 exactly, so the face distance is the rectangle's to
// the bit. Target bound 1e-12.
TEST(DemMesh, RollingOverFineMeshMatchesRectangle) {
  const double L = 20 * kR;
  const double E_eff = kE / (2.0 * (1.0 - kNu * kNu));
  const double d_eq = std::pow(sphere_mass(kR) * 9.81 / (4.0 / 3.0 * E_eff * std::sqrt(kR)), 2.0 / 3.0);
  const Vec3 x0{0.3 * L, 0.6 * L, kR - d_eq};  // starts on a vertex shared by 8 triangles
  const Vec3 v0{0.6, -0.4, 0};
  std::int64_t rebuilds = 0;
  const Trace m = run_square(true, x0, v0, 30000, RollingModel::epsd2, {}, L, {}, 20, &rebuilds);
  const Trace r = run_square(false, x0, v0, 30000, RollingModel::epsd2);
  const Vec3 d = m.x.back() - x0;
  std::printf("  fine mesh: travelled %.2f cells, %lld rebuilds\n", norm(d) / (L / 20), static_cast<long long>(rebuilds));
  EXPECT_GT(norm(d), 2.0 * L / 20);  // crosses several cells (and their edges and vertices)
  EXPECT_GE(rebuilds, 4);
  for (std::size_t k = 0; k < m.contacts.size(); ++k) ASSERT_EQ(m.contacts[k], 1) << "step " << k << " x = " << m.x[k].x / (L / 20) << ", " << m.x[k].y / (L / 20) << " z " << m.x[k].z;
  expect_same_trace(m, r, 1e-12);
}

// Restitution off a mesh (docs/theory/contact.md §1.3: e exactly with limit_force off, minus
// the velocity-Verlet error ≈ 0.1 % at ~100 steps per contact): on a tilted
// face and on the vertex shared by six coplanar triangles (which must count
// once). Issue tolerance 0.5 %.
TEST(DemMesh, RestitutionOffFaceAndSharedVertex) {
  const double e = 0.5, v0 = 0.5;
  const double m = sphere_mass(kR);
  const double E_eff = kE / (2.0 * (1.0 - kNu * kNu));
  const OdeResult ode = hertz_ode(E_eff, kR, m, e, v0);
  const double dt = ode.duration / 97.3;
  const double L = 10 * kR;
  const Vec3 tilt = Vec3{1, 1, 1} / std::sqrt(3.0);
  for (int c = 0; c < 2; ++c) {
    parallel::Decomposition decomp;
    parallel::Comm comm;
    DemSolver s(mesh_config(dt, e, 0.3, 0.0, RollingModel::none, false), decomp, comm);
    Vec3 n;
    Vec3 hit;
    if (c == 0) {  // face of a tilted triangle, normal (1,1,1)/√3
      const Triangle t{{{L, 0, 0}, {0, L, 0}, {0, 0, L}}};
      s.add_mesh_wall({t}, 1);
      n = tilt;
      hit = Vec3{L, L, L} / 3.0;
    } else {  // hexagon fan around the origin
      std::vector<Triangle> fan;
      for (int k = 0; k < 6; ++k) {
        const double a0 = k * kPiT / 3, a1 = (k + 1) * kPiT / 3;
        fan.push_back({{{0, 0, 0}, {L * std::cos(a0), L * std::sin(a0), 0}, {L * std::cos(a1), L * std::sin(a1), 0}}});
      }
      s.add_mesh_wall(fan, 1);
      n = {0, 0, 1};
      hit = {};
    }
    s.particles().add(0, 0, kR, m, hit + n * (1.2 * kR), n * -v0, {});
    s.setup();
    int steps = 0;
    bool started = false;
    for (int k = 0; k < 20000; ++k) {
      s.step();
      const auto cc = s.contact_count();
      EXPECT_LE(cc, 1);
      if (cc > 0) {
        started = true;
        ++steps;
      } else if (started) {
        break;
      }
    }
    const Vec3 v = s.particles().v[0];
    const double e_sim = dot(v, n) / v0;
    std::printf("  mesh %s: e_sim %.6f (%.3f %%), %d steps in contact, tangential |v_t| %.2e m/s\n",
                c == 0 ? "tilted face" : "shared vertex of 6", e_sim, 100 * (e_sim / e - 1), steps,
                norm(v - dot(v, n) * n));
    EXPECT_GE(steps, 50);
    EXPECT_NEAR(e_sim, e, 0.005 * e);
    EXPECT_LT(norm(v - dot(v, n) * n), 1e-12);  // straight back along the normal
  }
}

// Static Hertz force of a sphere at rest overlapping the mesh by δ at its
// closest point p: F = (4/3) E* sqrt(r δ) δ along (x − p)/|x − p| (docs/theory/contact.md §1.1,
// §1.3; no dashpot at zero velocity). Set-up evaluation only.
struct StaticResult {
  Vec3 f;
  std::int64_t contacts;
};
StaticResult static_force(const std::vector<Triangle>& tris, const Vec3& x, bool two_sided = false) {
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemSolver s(mesh_config(1e-7, 0.5, 0.4, 0.0, RollingModel::none, false), decomp, comm);
  s.add_mesh_wall(tris, 1, two_sided);
  s.particles().add(0, 0, kR, sphere_mass(kR), x, {}, {});
  s.setup();
  return {s.particles().f[0], s.contact_count()};
}

void expect_hertz(const StaticResult& r, const Vec3& x, const Vec3& p) {
  const double E_eff = kE / (2.0 * (1.0 - kNu * kNu));
  const Vec3 d = x - p;
  const double delta = kR - norm(d);
  const double F = 4.0 / 3.0 * E_eff * std::sqrt(kR * delta) * delta;
  EXPECT_EQ(r.contacts, 1);
  // 1e-12: the same formula evaluated in a different order.
  EXPECT_NEAR(norm(r.f - d / norm(d) * F), 0.0, 1e-12 * F) << "F = (" << r.f.x << ", " << r.f.y << ", " << r.f.z << ")";
}

TEST(DemMesh, EdgeVertexAndRidgeContactsUseClosestPoint) {
  const double L = 10 * kR;
  const std::vector<Triangle> one{{{{0, 0, 0}, {L, 0, 0}, {0, L, 0}}}};
  // Edge region of edge (0,0)–(L,0): closest point (L/2, 0, 0).
  Vec3 x{0.5 * L, -0.5 * kR, 0.7 * kR};
  expect_hertz(static_force(one, x), x, {0.5 * L, 0, 0});
  // Vertex region of the origin.
  x = {-0.4 * kR, -0.3 * kR, 0.6 * kR};
  expect_hertz(static_force(one, x), x, {0, 0, 0});
  // Hypotenuse edge: closest point is the projection onto it.
  x = {0.6 * L + 0.3 * kR, 0.4 * L + 0.3 * kR, 0.5 * kR};
  expect_hertz(static_force(one, x), x, {0.6 * L, 0.4 * L, 0});
  // Convex ridge (roof along the y axis, 30° slopes): both triangles of the
  // ridge give the same edge point, counted once.
  const double c = std::cos(kPiT / 6) * L, h = std::sin(kPiT / 6) * L;
  const std::vector<Triangle> roof{{{{0, 0, 0}, {0, L, 0}, {-c, L, -h}}}, {{{0, 0, 0}, {-c, L, -h}, {-c, 0, -h}}},
                                   {{{0, 0, 0}, {c, 0, -h}, {c, L, -h}}}, {{{0, 0, 0}, {c, L, -h}, {0, L, 0}}}};
  x = {0.1 * kR, 0.5 * L, 0.9 * kR};
  expect_hertz(static_force(roof, x), x, {0, 0.5 * L, 0});
  // The same roof cut into 4 segments along y (0.4 r long): the sphere's
  // foot lies inside segment 2, the segment ends (vertices) are within r of
  // the centre but behind the ridge contact's tangent plane: one contact.
  std::vector<Triangle> roof4;
  const double s = 0.4 * kR;
  for (int k = 0; k < 4; ++k) {
    const double y0 = k * s, y1 = (k + 1) * s;
    roof4.push_back({{{0, y0, 0}, {0, y1, 0}, {-c, y1, -h}}});
    roof4.push_back({{{0, y0, 0}, {-c, y1, -h}, {-c, y0, -h}}});
    roof4.push_back({{{0, y0, 0}, {c, y0, -h}, {c, y1, -h}}});
    roof4.push_back({{{0, y0, 0}, {c, y1, -h}, {0, y1, 0}}});
  }
  x = {0.05 * kR, 2.3 * s, 0.9 * kR};
  expect_hertz(static_force(roof4, x), x, {0, 2.3 * s, 0});
  // One-sided: a sphere behind the face does not touch; two-sided it does, normal −z.
  x = {0.2 * L, 0.2 * L, -0.8 * kR};
  EXPECT_EQ(static_force(one, x).contacts, 0);
  expect_hertz(static_force(one, x, true), x, {0.2 * L, 0.2 * L, 0});
}

// Concave valley (two faces at 90°): two distinct contacts, one per face.
TEST(DemMesh, ConcaveCornerGivesTwoContacts) {
  const double L = 10 * kR;
  const std::vector<Triangle> v{{{{0, 0, 0}, {L, 0, 0}, {L, L, 0}}}, {{{0, 0, 0}, {L, L, 0}, {0, L, 0}}},
                                {{{0, 0, 0}, {0, L, 0}, {0, L, L}}}, {{{0, 0, 0}, {0, L, L}, {0, 0, L}}}};
  const Vec3 x{0.95 * kR, 0.5 * L, 0.9 * kR};
  const StaticResult r = static_force(v, x);
  EXPECT_EQ(r.contacts, 2);
  const double E_eff = kE / (2.0 * (1.0 - kNu * kNu));
  auto F = [&](double dist) { const double d = kR - dist; return 4.0 / 3.0 * E_eff * std::sqrt(kR * d) * d; };
  EXPECT_NEAR(r.f.x, F(0.95 * kR), 1e-12 * F(0.95 * kR));
  EXPECT_NEAR(r.f.z, F(0.9 * kR), 1e-12 * F(0.9 * kR));
  EXPECT_NEAR(r.f.y, 0.0, 1e-12 * F(0.9 * kR));
}

// Moving two-triangle gate (vertical square, normal +x) accelerating then at
// constant speed (piecewise law, continuous): the wall follows the law, its
// candidates are refreshed by the skin criterion while it moves many skins,
// and the pushed sphere sees bitwise the force of a rectangle gate with the
// same law (1e-14 bound).
TEST(DemMesh, MovingGateFollowsLawAndMatchesRectangle) {
  const double L = 10 * kR;
  const double a = 200.0, t1 = 1e-3;  // m/s², s: v = 0.2 m/s after t1
  WallMotion::Segment s0{0.0, {Vec3{}, Vec3{}, Vec3{0.5 * a, 0, 0}}};
  WallMotion::Segment s1{t1, {Vec3{0.5 * a * t1 * t1, 0, 0}, Vec3{a * t1, 0, 0}}};
  const WallMotion law = WallMotion::piecewise({s0, s1});
  Trace tr[2];
  std::int64_t rebuilds = 0;
  for (int mesh = 0; mesh < 2; ++mesh) {
    parallel::Decomposition decomp;
    parallel::Comm comm;
    DemConfig cfg = mesh_config(2e-7, 0.5, 0.4, 0.0, RollingModel::none, false);
    cfg.skin = 0.1 * kR;  // skin/2 = 7.5e-5 m: the gate's 3e-4 m travel forces several rebuilds
    DemSolver s(cfg, decomp, comm);
    const Vec3 o{0, -0.5 * L, -0.5 * L}, ea{0, L, 0}, eb{0, 0, L};  // normal ea × eb = +x
    const int id = mesh ? s.add_mesh_wall({{{o, o + ea, o + ea + eb}}, {{o, o + ea + eb, o + eb}}}, 1, false, law)
                        : s.add_rect_wall(o, ea, eb, 1, false, law);
    s.particles().add(0, 0, kR, sphere_mass(kR), {1.02 * kR, 0, 0}, {}, {});
    s.setup();
    for (int k = 0; k < 10000; ++k) {
      s.step();
      tr[mesh].f.push_back(s.particles().f[0]);
      tr[mesh].x.push_back(s.particles().x[0]);
      tr[mesh].contacts.push_back(s.contact_count());
      const Vec3 d = s.walls()[id].offset;
      EXPECT_TRUE(d == law.displacement(s.time()));
    }
    const double t = s.time();
    EXPECT_NEAR(s.walls()[id].offset.x, 0.5 * a * t1 * t1 + a * t1 * (t - t1), 1e-15);
    if (mesh) rebuilds = s.rebuild_count();
  }
  std::int64_t pushed = 0;
  for (auto c : tr[1].contacts) pushed += c;
  EXPECT_GT(pushed, 100);
  EXPECT_GE(rebuilds, 4);  // travel 3e-4 m = 4 × skin/2
  EXPECT_GT(tr[1].x.back().x, 1.02 * kR + 1e-4);  // the gate pushed the sphere
  EXPECT_LE(max_rel(tr[1].f, tr[0].f), 1e-14);
  EXPECT_LE(max_rel(tr[1].x, tr[0].x), 1e-14);
  EXPECT_EQ(tr[1].contacts, tr[0].contacts);
}

// save_state / load_state with a mesh wall in contact (candidate lists and
// the per-mesh history travel with the state): bit-for-bit continuation.
TEST(DemMesh, RestartContinuesBitForBit) {
  const double L = 20 * kR;
  auto make = [&](parallel::Decomposition& d, parallel::Comm& c) {
    auto s = std::make_unique<DemSolver>(mesh_config(2e-7, 0.5, 0.4, 0.2, RollingModel::epsd2, true), d, c);
    s->add_mesh_wall(square(L), 1, false, WallMotion::constant({0.01, 0, 0}));
    s->particles().add(0, 0, kR, sphere_mass(kR), {0.49 * L, 0.51 * L, kR - 3e-8}, {0.3, -0.3, 0}, {});
    s->setup();
    return s;
  };
  parallel::Decomposition decomp;
  parallel::Comm comm;
  auto a = make(decomp, comm);
  a->run(3000);
  core::ByteWriter w;
  a->save_state(w);
  a->run(3000);
  auto b = make(decomp, comm);
  std::vector<char> buf = w.take();
  core::ByteReader r(buf);
  b->load_state(r);
  EXPECT_TRUE(r.done());
  b->run(3000);
  EXPECT_EQ(a->contact_count(), 1);
  EXPECT_TRUE(a->particles().x[0] == b->particles().x[0]);
  EXPECT_TRUE(a->particles().v[0] == b->particles().v[0]);
  EXPECT_TRUE(a->particles().omega[0] == b->particles().omega[0]);
  EXPECT_TRUE(a->particles().f[0] == b->particles().f[0]);
}

TEST(DemMesh, InputChecks) {
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemSolver s(mesh_config(1e-7, 0.5, 0.4, 0.0, RollingModel::none, false), decomp, comm);
  auto key = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const core::InputError& e) {
      return e.key();
    }
    return std::string();
  };
  EXPECT_EQ(key([&] { s.add_mesh_wall(std::vector<Triangle>{}, 1); }), "walls[0].triangles");
  EXPECT_EQ(key([&] { s.add_mesh_wall(square(1.0), 7); }), "walls[0].type");
  EXPECT_EQ(key([&] { s.add_mesh_wall({{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}}}, 1); }), "walls[0].triangles[0]");
  EXPECT_EQ(key([&] { s.add_mesh_wall(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 3}, 1); }),
            "walls[0].indices[2]");
  EXPECT_EQ(s.add_mesh_wall(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}, 1), 0);
}

}  // namespace
}  // namespace gf::dem::test
