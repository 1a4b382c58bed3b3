// Many-particle behaviour of DemSolver: energy conservation, periodic images,
// moving walls, restart, block-count independence.
#include <gtest/gtest.h>

#include <cstdio>

#include "dem_test_util.hpp"
#include "grainflow/core/error.hpp"

namespace gf::dem::test {
namespace {

// Total mechanical energy: kinetic + Hertz elastic energy (8/15) E* sqrt(R*) δ^{5/2}
// of every pair and wall contact (the integral of the contact.md §1.3 spring force).
double mechanical_energy(const DemSolver& s, double box) {
  const auto& p = s.particles();
  const double E_eff = kE / (2 * (1 - kNu * kNu));
  double e = s.kinetic_energy().total();
  for (int i = 0; i < p.n_local; ++i) {
    for (int j = i + 1; j < p.n_local; ++j) {
      const double d = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
      const double R = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      if (d > 0) e += 8.0 / 15.0 * E_eff * std::sqrt(R) * std::pow(d, 2.5);
    }
    for (int dd = 0; dd < 3; ++dd)
      for (double h : {p.x[i][dd], box - p.x[i][dd]}) {
        const double d = p.radius[i] - h;
        if (d > 0) e += 8.0 / 15.0 * E_eff * std::sqrt(p.radius[i]) * std::pow(d, 2.5);
      }
  }
  return e;
}

// Frictionless, e = 1 (β_e = 0: no dashpot), no gravity: 8 spheres in a
// closed box of planes. Velocity Verlet is symplectic, so the energy error
// stays bounded, of order (Δt/t_c)² of the contact energy, and does not drift;
// 1e-4 over 1e5 steps is the target bound (≈ 180 steps per contact here).
TEST(DemSystem, FrictionlessElasticSystemConservesEnergy) {
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemConfig cfg = make_config(2e-7, 1.0, 0.0, 0.0);
  cfg.materials = make_materials(1.0, 0.0, 0.0, 2);
  DemSolver s(cfg, decomp, comm);
  const double box = 0.012;
  s.add_plane_wall({0, 0, 0}, {1, 0, 0}, 1);
  s.add_plane_wall({0, 0, 0}, {0, 1, 0}, 1);
  s.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
  s.add_plane_wall({box, box, box}, {-1, 0, 0}, 1);
  s.add_plane_wall({box, box, box}, {0, -1, 0}, 1);
  s.add_plane_wall({box, box, box}, {0, 0, -1}, 1);
  add_lattice(s, 2, 0.5 * box, {0, 0, 0}, 1.0, 7);
  s.setup();
  const double e0 = mechanical_energy(s, box);
  double worst = 0.0;
  std::int64_t contact_steps = 0;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    contact_steps += s.contact_count() > 0;
    if (k % 50 == 0) worst = std::max(worst, std::fabs(mechanical_energy(s, box) / e0 - 1));
  }
  const double e1 = mechanical_energy(s, box);
  worst = std::max(worst, std::fabs(e1 / e0 - 1));
  std::printf("[ energy ] 1e5 steps, steps with contacts %lld, rebuilds %lld, max |dE/E| %.3e, end %.3e\n",
              static_cast<long long>(contact_steps), static_cast<long long>(s.rebuild_count()), worst, e1 / e0 - 1);
  EXPECT_GT(contact_steps, 1000);  // the test must exercise contacts
  EXPECT_LT(worst, 1e-4);
}

// Two spheres approach each other across the periodic x boundary: the pair
// is found through the ghost image, and the collision gives restitution e.
TEST(DemSystem, ContactAcrossPeriodicBoundary) {
  const double L = 0.02, e = 0.84, v0 = 0.5;
  const parallel::Decomposition decomp = make_decomp({0, 0, 0}, {L, L, L}, {true, false, false}, {1, 1, 1});
  parallel::Comm comm;
  DemSolver s(make_config(2e-7, e, 0.3, 0.0), decomp, comm);
  const double m = sphere_mass(kR), gap = 0.2 * kR;
  s.particles().add(0, 0, kR, m, {kR + 0.5 * gap, 0.01, 0.01}, {-0.5 * v0, 0, 0}, {});
  s.particles().add(1, 0, kR, m, {L - kR - 0.5 * gap, 0.01, 0.01}, {0.5 * v0, 0, 0}, {});
  s.setup();
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    s.step();
    touched |= s.contact_count() > 0;
  }
  ASSERT_TRUE(touched);
  const Snapshot sn = snapshot(s.particles());
  const double e_sim = (sn.v[0].x - sn.v[1].x) / v0;
  std::printf("[ periodic ] restitution across the boundary %.6f (e = %.2f)\n", e_sim, e);
  EXPECT_NEAR(e_sim, e, 0.005 * e);
  EXPECT_EQ(s.contact_count(), 0);
}

// A sphere flying through the periodic boundary is wrapped into the box.
TEST(DemSystem, PeriodicWrap) {
  const double L = 0.02;
  const parallel::Decomposition decomp = make_decomp({0, 0, 0}, {L, L, L}, {true, true, true}, {1, 1, 1});
  parallel::Comm comm;
  DemSolver s(make_config(1e-6, 0.9, 0.3, 0.0), decomp, comm);
  s.particles().add(0, 0, kR, sphere_mass(kR), {0.019, 0.001, 0.01}, {1.0, -0.5, 0.0}, {});
  s.setup();
  s.run(5000);  // 5 mm in x, 2.5 mm in −y: crosses x = L and y = 0
  const Vec3 x = s.particles().x[0];
  const Vec3 expect{0.019 + 0.005 - L, 0.001 - 0.0025 + L, 0.01};
  for (int d = 0; d < 3; ++d) {
    EXPECT_GE(x[d], 0.0);
    EXPECT_LT(x[d], L);
    EXPECT_NEAR(x[d], expect[d], 1e-12);
  }
}

// The gate law of docs/collapse.md §5 as a piecewise polynomial:
// the wall's offset and velocity follow it, and a sphere resting on a floor
// lifted at constant speed rides on it.
TEST(DemSystem, MovingWallFollowsItsLaw) {
  const double ts = 0.087;
  auto z = [](double t) { return -10.9 * t * t * t + 4.054 * t * t + 0.3443 * t; };
  WallMotion gate = WallMotion::piecewise({{0.0, {{}, {0, 0, 0.3443}, {0, 0, 4.054}, {0, 0, -10.9}}},
                                           {ts, {{0, 0, z(ts)}, {0, 0, 0.8}}}});
  for (double t : {0.0, 0.01, 0.05, 0.0869, 0.087, 0.1, 0.15}) {
    const double ze = t < ts ? z(t) : z(ts) + 0.8 * (t - ts);
    const double ve = t < ts ? -32.7 * t * t + 8.108 * t + 0.3443 : 0.8;
    EXPECT_NEAR(gate.displacement(t).z, ze, 1e-15);
    EXPECT_NEAR(gate.velocity_at(t).z, ve, 1e-13);
  }
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemConfig cfg = make_config(1e-6, 0.5, 0.5, 0.0);
  cfg.materials = make_materials(0.5, 0.5, 0.0, 2);
  cfg.gravity = {0, 0, -9.81};
  DemSolver s(cfg, decomp, comm);
  const double vw = 0.05;
  s.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1, WallMotion::constant({0, 0, vw}));
  const double m = sphere_mass(kR);
  const double E_eff = kE / (2 * (1 - kNu * kNu));
  const double d_eq = std::pow(m * 9.81 / (4.0 / 3.0 * E_eff * std::sqrt(kR)), 2.0 / 3.0);
  s.particles().add(0, 0, kR, m, {0, 0, kR - d_eq}, {}, {});
  s.setup();
  s.run(40000);  // 40 ms: the wall rises 2 mm; the start-up bounce has died out
  EXPECT_NEAR(s.walls()[0].offset.z, vw * s.time(), 1e-15);
  const double h = s.particles().x[0].z - s.walls()[0].offset.z;
  std::printf("[ moving wall ] sphere centre above the wall %.6e m (r - d_eq = %.6e), v_z %.5f\n", h, kR - d_eq,
              s.particles().v[0].z);
  EXPECT_NEAR(h, kR - d_eq, 0.05 * d_eq + 1e-9);
  EXPECT_NEAR(s.particles().v[0].z, vw, 0.01 * vw);
}

// A lively packing in a box with a periodic axis, friction, rolling (EPSD2)
// and gravity, used for restart and block tests.
struct PackRun {
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemSolver solver;
  explicit PackRun(const parallel::Decomposition& d, RollingModel roll = RollingModel::epsd2)
      : decomp(d), solver(config(roll), decomp, comm) {
    const double L = 0.015;
    solver.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
    solver.add_plane_wall({0, 0, 0}, {0, 1, 0}, 1);
    solver.add_plane_wall({0, L, 0}, {0, -1, 0}, 1);
    solver.add_rect_wall({0, 0, 0.016}, {L, 0, 0}, {0, L, 0}, 1, true);  // a lid, two-sided
    add_lattice(solver, 4, 0.00335, {0.0002, 0.0002, 0.0002}, 1.0, 11);
    solver.setup();
  }
  static DemConfig config(RollingModel roll) {
    DemConfig c = make_config(1e-6, 0.84, 0.48, 0.05, roll);
    c.materials = make_materials(0.84, 0.48, 0.05, 2);
    c.gravity = {0.3, 0.0, -9.81};
    return c;
  }
};

parallel::Decomposition pack_decomp(std::array<int, 3> blocks) {
  return make_decomp({0, 0, 0}, {0.015, 0.015, 0.02}, {true, false, false}, blocks);
}

TEST(DemSystem, RestartContinuesBitForBit) {
  PackRun a(pack_decomp({1, 1, 1}));
  a.solver.run(3000);
  core::ByteWriter w;
  a.solver.save_state(w);
  std::int64_t max_contacts = 0;
  for (int k = 0; k < 3000; ++k) {
    a.solver.step();
    max_contacts += a.solver.contact_count();
  }
  PackRun b(pack_decomp({1, 1, 1}));  // fresh solver, same walls; its own setup state is overwritten
  std::vector<char> buf = w.take();
  core::ByteReader r(buf);
  b.solver.load_state(r);
  EXPECT_TRUE(r.done());
  b.solver.run(3000);
  std::printf("[ restart ] contact-steps %lld, rebuilds %lld\n", static_cast<long long>(max_contacts),
              static_cast<long long>(a.solver.rebuild_count()));
  EXPECT_GT(max_contacts, 1000);  // contacts (and their histories) span the restart
  EXPECT_GT(a.solver.rebuild_count(), 2);
  EXPECT_EQ(a.solver.step_count(), b.solver.step_count());
  EXPECT_EQ(a.solver.rebuild_count(), b.solver.rebuild_count());
  const Snapshot sa = snapshot(a.solver.particles()), sb = snapshot(b.solver.particles());
  ASSERT_EQ(sa.id, sb.id);
  for (std::size_t i = 0; i < sa.id.size(); ++i) {
    EXPECT_EQ(sa.x[i], sb.x[i]);
    EXPECT_EQ(sa.v[i], sb.v[i]);
    EXPECT_EQ(sa.w[i], sb.w[i]);
  }
}

// One block or 2×2×2 blocks on one rank: the same particles are owned by the
// same rank, so the result must be identical (bitwise).
TEST(DemSystem, OneBlockAndManyBlocksAgree) {
  PackRun a(pack_decomp({1, 1, 1}));
  PackRun b(pack_decomp({2, 2, 2}));
  a.solver.run(1000);
  b.solver.run(1000);
  const Snapshot sa = snapshot(a.solver.particles()), sb = snapshot(b.solver.particles());
  ASSERT_EQ(sa.id, sb.id);
  for (std::size_t i = 0; i < sa.id.size(); ++i) {
    EXPECT_EQ(sa.x[i], sb.x[i]);
    EXPECT_EQ(sa.v[i], sb.v[i]);
  }
  EXPECT_EQ(a.solver.contact_count(), b.solver.contact_count());
}

// Periodic ghosts are computed on both sides of the boundary; the result
// must equal that of the same packing shifted so that no pair crosses it...
// which is not possible for a dense periodic box, so instead check momentum:
// with gravity off and no walls touching, pair forces cancel in total.
TEST(DemSystem, PairForcesThroughGhostsConserveMomentum) {
  const double L = 0.0138;
  const parallel::Decomposition decomp = make_decomp({0, 0, 0}, {L, L, L}, {true, true, true}, {1, 1, 1});
  parallel::Comm comm;
  DemConfig cfg = make_config(1e-6, 0.84, 0.48, 0.05, RollingModel::epsd2);
  DemSolver s(cfg, decomp, comm);
  add_lattice(s, 4, L / 4, {0, 0, 0}, 0.5, 3);
  s.setup();
  auto momentum = [&]() {
    Vec3 P;
    for (int i = 0; i < s.particles().n_local; ++i) P += s.particles().v[i] * s.particles().mass[i];
    return P;
  };
  const Vec3 P0 = momentum();
  std::int64_t max_contacts = 0;
  for (int k = 0; k < 3000; ++k) {
    s.step();
    max_contacts = std::max(max_contacts, s.contact_count());
  }
  const Vec3 P1 = momentum();
  const double scale = 64 * sphere_mass(kR) * 0.5;
  EXPECT_GT(max_contacts, 5);
  EXPECT_NEAR(P1.x, P0.x, 1e-12 * scale);
  EXPECT_NEAR(P1.y, P0.y, 1e-12 * scale);
  EXPECT_NEAR(P1.z, P0.z, 1e-12 * scale);
}

}  // namespace
}  // namespace gf::dem::test

namespace gf::dem::test {
namespace {

// The threaded contact loop adds the contacts in list order: 1 and 2 threads
// give bitwise the same trajectories.
TEST(DemSystem, OneAndTwoThreadsAgreeBitwise) {
  Snapshot s[2];
  for (int t = 0; t < 2; ++t) {
    const parallel::Decomposition decomp =
        make_decomp({0, 0, 0}, {0.0138, 0.0138, 0.0138}, {true, true, true}, {1, 1, 1});
    parallel::Comm comm;
    DemConfig cfg = make_config(1e-6, 0.84, 0.48, 0.05, RollingModel::epsd2);
    cfg.threads = t + 1;
    DemSolver solver(cfg, decomp, comm);
    add_lattice(solver, 6, 0.0138 / 6, {0, 0, 0}, 0.5, 3, 1.16e-3, 0.005);  // touching neighbours
    solver.setup();
    solver.run(500);
    EXPECT_GT(solver.contact_count(), 2 * 64);  // enough contacts for the threaded path
    s[t] = snapshot(solver.particles());
  }
  ASSERT_EQ(s[0].id, s[1].id);
  for (std::size_t i = 0; i < s[0].id.size(); ++i) {
    EXPECT_EQ(s[0].x[i], s[1].x[i]);
    EXPECT_EQ(s[0].v[i], s[1].v[i]);
    EXPECT_EQ(s[0].w[i], s[1].w[i]);
  }
}

}  // namespace
}  // namespace gf::dem::test

namespace gf::dem::test {
namespace {

// A finite rectangle (one-sided, normal +z): a sphere dropped inside its
// extent rebounds with e, one dropped outside passes by, and one hitting the
// edge is deflected outwards (the contact normal points from the edge line to
// the centre).
TEST(DemSystem, RectangleWallFaceEdgeAndOutside) {
  const double e = 0.84, v0 = 0.5, L = 0.01;
  double vx[3], vz[3];
  const double x0[3] = {0.5 * L, 2.0 * L, L + 0.5 * kR};
  for (int c = 0; c < 3; ++c) {
    parallel::Decomposition none;
    parallel::Comm comm;
    DemConfig cfg = make_config(2e-7, e, 0.0, 0.0);
    cfg.materials = make_materials(e, 0.0, 0.0, 2);
    DemSolver s(cfg, none, comm);
    s.add_rect_wall({0, 0, 0}, {L, 0, 0}, {0, L, 0}, 1, false);
    s.particles().add(0, 0, kR, sphere_mass(kR), {x0[c], 0.5 * L, kR + 1e-4}, {0, 0, -v0}, {});
    s.setup();
    s.run(8000);  // 1.6 ms: the edge case closes a 0.17 mm gap at the end of its fall
    vx[c] = s.particles().v[0].x;
    vz[c] = s.particles().v[0].z;
  }
  EXPECT_NEAR(vz[0], e * v0, 0.005 * e * v0);  // face: restitution e
  EXPECT_EQ(vx[0], 0.0);
  EXPECT_EQ(vz[1], -v0);                        // outside: untouched
  EXPECT_GT(vx[2], 0.1 * v0);                   // edge: pushed away from the rectangle
  EXPECT_GT(vz[2], -v0);
}

// Added mass (docs/theory/forces.md §6.5): a force F on a free sphere gives dv/dt = F / (m_p + c_VM rho_f V_p)
// exactly (constant force, velocity Verlet is exact for it); gravity keeps m_p g. Here no gravity and a
// constant external force through f_ext: after n steps v = n dt F / (m_p + m_a), to round-off.
TEST(DemSystem, AddedMassDividesTheTranslationalUpdate) {
  parallel::Decomposition d;
  parallel::Comm comm;
  DemConfig cfg = make_config(1e-6, 0.5, 0.5, 0.0);
  cfg.added_mass_density = 0.5 * 1000.0;  // c_VM rho_f for water
  DemSolver s(cfg, d, comm);
  const double m = sphere_mass(kR);
  const double m_a = 0.5 * 1000.0 * 4.0 / 3.0 * kPiT * kR * kR * kR;
  s.particles().add(0, 0, kR, m, {0, 0, 0}, {}, {});
  s.setup();
  const Vec3 F{0.0, 0.0, 1e-4};  // [N]
  s.particles().f_ext[0] = F;
  s.particles().f[0] += F;  // held force, as the coupler sets it between intervals
  s.run(1000);
  EXPECT_NEAR(s.particles().v[0].z, 1000 * 1e-6 * F.z / (m + m_a), 1e-12 * F.z / m);
  DemConfig bad = cfg;
  bad.added_mass_density = -1.0;
  EXPECT_THROW(DemSolver(bad, d, comm), core::InputError);
}

}  // namespace
}  // namespace gf::dem::test

