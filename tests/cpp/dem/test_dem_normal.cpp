// Normal impact, sphere–sphere and sphere–wall, through the full solver:
// restitution, contact duration and peak overlap against the damped-Hertz ODE
// integrated independently (dem_test_util.hpp). docs/theory/contact.md §1.3: with
// limit_force off the dashpot gives restitution exactly e, so the only error
// is the velocity-Verlet one (≈ −0.3 % at 50 steps/contact for e = 0.5); the
// tests use ≈ 97 steps per contact, and the 0.5 % / 1 % tolerances of the
// issue. Start and end of the contact are interpolated between steps.
#include <gtest/gtest.h>

#include <cstdio>

#include "dem_test_util.hpp"

namespace gf::dem::test {
namespace {

struct Impact {
  double restitution;
  double duration;
  double peak;
  int steps_in_contact;
};

Impact run_impact(bool wall, double e, double v0, double dt) {
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemConfig cfg = make_config(dt, e, 0.3, 0.0);
  cfg.materials = make_materials(e, 0.3, 0.0, 2);
  DemSolver s(cfg, decomp, comm);
  const double m = sphere_mass(kR);
  const double gap = 0.2 * kR;
  if (wall) {
    s.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
    s.particles().add(0, 0, kR, m, {0, 0, kR + gap}, {0, 0, -v0}, {});
  } else {
    s.particles().add(0, 0, kR, m, {-kR - 0.5 * gap, 0, 0}, {0.5 * v0, 0, 0}, {});
    s.particles().add(1, 0, kR, m, {kR + 0.5 * gap, 0, 0}, {-0.5 * v0, 0, 0}, {});
  }
  s.setup();
  Impact r{0, 0, 0, 0};
  const auto& p = s.particles();
  auto find = [&](std::int64_t id) {
    for (int i = 0; i < p.n_local; ++i)
      if (p.id[i] == id) return i;
    return -1;
  };
  // Overlap from the positions; the start and end of the contact are found
  // by linear interpolation between steps.
  auto overlap = [&]() {
    if (wall) return kR - p.x[find(0)].z;
    return 2.0 * kR - core::norm(p.x[find(1)] - p.x[find(0)]);
  };
  bool started = false;
  double t_start = 0.0, d_prev = overlap();
  for (int k = 1; k < 200000; ++k) {
    s.step();
    const double d = overlap();
    const bool touching = s.contact_count() > 0;
    EXPECT_EQ(touching, d > 0.0);
    if (touching) {
      if (!started) t_start = (k - 1 + d_prev / (d_prev - d)) * dt;
      started = true;
      ++r.steps_in_contact;
      r.peak = std::max(r.peak, s.max_overlap_ratio() * kR);
    } else if (started) {
      r.duration = (k - 1 + d_prev / (d_prev - d)) * dt - t_start;
      break;
    }
    d_prev = d;
  }
  if (wall) {
    r.restitution = p.v[find(0)].z / v0;
  } else {
    r.restitution = (p.v[find(1)].x - p.v[find(0)].x) / v0;
  }
  return r;
}

class NormalImpact : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(NormalImpact, RestitutionDurationPeakMatchOde) {
  const bool wall = std::get<0>(GetParam());
  const double e = std::get<1>(GetParam());
  const double v0 = 0.5;  // approach speed [m/s]
  const double m = sphere_mass(kR);
  const double E_eff = kE / (2.0 * (1.0 - kNu * kNu));  // same material both sides (§1.1)
  const double R_eff = wall ? kR : 0.5 * kR;
  const double m_eff = wall ? m : 0.5 * m;
  const OdeResult ode = hertz_ode(E_eff, R_eff, m_eff, e, v0);
  // The ODE itself reproduces e (docs/theory/contact.md §1.3: agreement to 1e-9 expected; 1e-6 allows for RK4 + interpolation).
  EXPECT_NEAR(ode.restitution, e, 1e-6 * e);
  const double dt = ode.duration / 97.3;  // not a whole number of steps per contact
  const Impact sim = run_impact(wall, e, v0, dt);
  std::printf("[ %s e=%.2f ] steps/contact %d, e_sim %.6f (%.3f %%), t_c %.4e vs ODE %.4e (%.3f %%), "
              "peak %.4e vs %.4e (%.3f %%)\n",
              wall ? "wall" : "pair", e, sim.steps_in_contact, sim.restitution, 100 * (sim.restitution / e - 1),
              sim.duration, ode.duration, 100 * (sim.duration / ode.duration - 1), sim.peak, ode.peak_overlap,
              100 * (sim.peak / ode.peak_overlap - 1));
  EXPECT_GE(sim.steps_in_contact, 50);
  EXPECT_NEAR(sim.restitution, e, 0.005 * e);
  EXPECT_NEAR(sim.duration, ode.duration, 0.01 * ode.duration);
  EXPECT_NEAR(sim.peak, ode.peak_overlap, 0.01 * ode.peak_overlap);
}

INSTANTIATE_TEST_SUITE_P(Dem, NormalImpact,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(0.98, 0.84, 0.5)));

}  // namespace
}  // namespace gf::dem::test
