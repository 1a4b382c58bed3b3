// Periodic channel held at a mean superficial velocity by the controller
// (CFDEM meanSupVelocityForce), the fixed-step/adaptive time step and the
// bit-for-bit restart from save_state/load_state.
#include <gtest/gtest.h>

#include <cmath>

#include "cfd_test_util.hpp"
#include "grainflow/core/error.hpp"

namespace gf::cfd {
namespace {

testing::Case channel(int ny) {
  testing::Case c;
  c.grid = grid::Grid::uniform({0, 0, 0}, {1, 1, 1.0 / ny}, {4, ny, 1});
  testing::set_periodic(c, 0);
  c.cfg.bc[2].type = BcType::wall;
  c.cfg.bc[3].type = BcType::wall;
  c.cfg.bc[4].type = BcType::slip;
  c.cfg.bc[5].type = BcType::slip;
  c.cfg.rho_f = 1000.0;
  c.cfg.nu_f = 1e-3;
  c.cfg.gravity = {0, 0, 0};
  c.cfg.dt = 0.05;
  return c;
}

TEST(Channel, MeanSuperficialVelocityController) {
  testing::Case c = channel(16);
  c.cfg.drive = Drive::mean_superficial_velocity;
  c.cfg.drive_axis = 0;
  c.cfg.drive_value = 0.1;  // target [m/s], Re = 100
  // A packed layer near the bottom wall (α_f = 0.5 with a drag coefficient)
  // makes the superficial and interstitial means differ.
  auto s = testing::make_solver(c);
  testing::for_cells(*s, s->alpha_f(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = x.y < 0.25 ? 0.5 : 1.0;
  });
  testing::for_cells(*s, s->K_pf(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = x.y < 0.25 ? 50.0 : 0.0;
  });
  s->sync();
  double worst_late = 0.0;
  for (int k = 0; k < 400; ++k) {
    s->step();
    if (k >= 100) worst_late = std::max(worst_late, std::abs(s->mean_superficial_velocity(0) - 0.1) / 0.1);
  }
  std::printf("controller: max relative deviation after step 100: %.3e, G = %.5g Pa/m\n", worst_late, s->drive_gradient());
  // Target: held within 0.1 % (after the start-up transient of 100 steps = 5 s).
  EXPECT_LT(worst_late, 1e-3);
}

TEST(Channel, ControllerFindsPoiseuilleGradient) {
  // Clear channel: the held flow needs G = 12 μ U/H² in steady state, reached
  // to the grid's O(Δy²) flow-rate error (2 Δy²/H², see the Poiseuille test).
  testing::Case c = channel(16);
  c.cfg.drive = Drive::mean_superficial_velocity;
  c.cfg.drive_value = 0.01;
  c.cfg.nu_f = 0.05;  // slowest decay time H²/(π² ν) = 2 s, 15 of them in the 30 s run
  auto s = testing::make_solver(c);
  for (int k = 0; k < 600; ++k) s->step();
  const double G_exact = 12.0 * c.cfg.rho_f * c.cfg.nu_f * 0.01;
  const double dy = 1.0 / 16;
  std::printf("controller: G = %.6g Pa/m, Poiseuille %.6g Pa/m\n", s->drive_gradient(), G_exact);
  EXPECT_NEAR(s->drive_gradient() / G_exact, 1.0, 3.0 * dy * dy);
}

TEST(Channel, RestartIsBitForBit) {
  testing::Case c = channel(16);
  c.cfg.drive = Drive::pressure_gradient;
  c.cfg.drive_value = 0.5;
  c.cfg.adaptive_dt = true;
  c.cfg.dt = 0.01;
  c.cfg.cfl_target = 0.4;
  auto a = testing::make_solver(c);
  for (int k = 0; k < 10; ++k) a->step();
  core::ByteWriter w;
  a->save_state(w);
  for (int k = 0; k < 10; ++k) a->step();
  auto b = testing::make_solver(c);
  core::ByteReader r(w.buffer());
  b->load_state(r);
  for (int k = 0; k < 10; ++k) b->step();
  EXPECT_EQ(a->time(), b->time());
  for (int d = 0; d < 2; ++d) EXPECT_TRUE(a->u(d).storage(0) == b->u(d).storage(0)) << "component " << d;
  EXPECT_TRUE(a->p_modified().storage(0) == b->p_modified().storage(0));
}

TEST(Channel, AdaptiveStepHoldsCourantTarget) {
  testing::Case c = channel(16);
  c.cfg.drive = Drive::pressure_gradient;
  c.cfg.drive_value = 2.0;
  c.cfg.adaptive_dt = true;
  c.cfg.cfl_target = 0.3;
  c.cfg.dt = 1e-3;
  auto s = testing::make_solver(c);
  StepReport rep;
  for (int k = 0; k < 200; ++k) rep = s->step();
  // Δt grows by at most 20 % a step until the CFL target binds.
  EXPECT_NEAR(rep.courant, 0.3, 0.03);
}

TEST(Channel, BadInputNamesTheKey) {
  testing::Case c = channel(8);
  c.cfg.nu_f = -1.0;
  try {
    testing::make_solver(c);
    FAIL() << "negative viscosity accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.key(), "cfd.nu_f");
  }
  testing::Case d = channel(8);
  d.cfg.bc[0].type = BcType::wall;  // the decomposition is periodic in x
  EXPECT_THROW(testing::make_solver(d), core::InputError);
}

TEST(Channel, BlowUpRaisesInstabilityAndKeepsState) {
  testing::Case c = channel(16);
  c.cfg.drive = Drive::pressure_gradient;
  c.cfg.drive_value = 1e6;  // accelerates the flow far beyond the Courant stop
  c.cfg.cfl_stop = 1.0;
  auto s = testing::make_solver(c);
  int k = 0;
  try {
    for (; k < 100; ++k) s->step();
    FAIL() << "no InstabilityError";
  } catch (const core::InstabilityError&) {
    EXPECT_EQ(s->steps(), k);  // the failed step was not committed
  }
}

}  // namespace
}  // namespace gf::cfd
