// VANS with prescribed void fraction: Ergun pressure drop of a fixed porous
// block (Models A and B), hydrostatic rest with a packed region, and mass
// conservation with a time-varying α_f.
#include <gtest/gtest.h>

#include <cmath>

#include "cfd_test_util.hpp"

namespace gf::cfd {
namespace {

// Ergun (1952) through docs/theory/drag.md §5.4: β_A = 150 α_p² μ/(α_f d²) + 1.75 α_p ρ |w|/d;
// −dp/dx = β_A U/α_f² for superficial velocity U.
double beta_ergun(double alpha_f, double mu, double rho, double d, double w) {
  const double ap = 1.0 - alpha_f;
  return 150.0 * ap * ap * mu / (alpha_f * d * d) + 1.75 * ap * rho * w / d;
}

double porous_pressure_drop_error(VansModel model) {
  const double L = 1.0, U = 0.01, rho = 1000.0, nu = 1e-6, d_p = 1e-3, a_bed = 0.4;
  const int n = 200;
  testing::Case c;
  c.grid = grid::Grid::uniform({0, 0, 0}, {L, 2 * L / n, L / n}, {n, 2, 1});
  c.cfg.model = model;
  c.cfg.rho_f = rho;
  c.cfg.nu_f = nu;
  c.cfg.gravity = {0, 0, 0};
  c.cfg.bc[0].type = BcType::inlet;
  c.cfg.bc[0].velocity = {U, 0, 0};
  c.cfg.bc[1].type = BcType::outlet;
  for (int s = 2; s < 6; ++s) c.cfg.bc[s].type = BcType::slip;
  c.cfg.dt = 1e-2;
  auto s = testing::make_solver(c);
  const double w = U / a_bed;  // interstitial slip velocity in the bed
  const double bA = beta_ergun(a_bed, rho * nu, rho, d_p, w);
  const double K = model == VansModel::A ? bA : bA / a_bed;  // K^B = K^A/α_f (docs/theory/vans.md §3.3, docs/theory/drag.md §5.1)
  testing::for_cells(*s, s->alpha_f(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = (x.x > 0.3 && x.x < 0.7) ? a_bed : 1.0;
  });
  testing::for_cells(*s, s->K_pf(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = (x.x > 0.3 && x.x < 0.7) ? K : 0.0;
  });
  testing::for_faces(*s, 0, [&](double& u, const core::Vec3& x, int, int, int, int) {
    u = (x.x > 0.3 && x.x < 0.7) ? w : U;
  });
  s->sync();
  for (int k = 0; k < 40; ++k) s->step();
  grid::BlockField<double> p(std::vector<grid::IndexBox>{s->box(0)}, 1, 1);
  s->pressure(p);
  const auto pv = p.view(0);
  // Cells at x = 0.2 and x = 0.8, both in clear fluid with uniform flow.
  const double dp = pv(40, 0, 0) - pv(160, 0, 0);
  const double exact = bA * U / (a_bed * a_bed) * 0.4;
  std::printf("porous block model %c: dp %.6g Pa, Ergun %.6g Pa, rel. err %.3e\n", model == VansModel::A ? 'A' : 'B',
              dp, exact, (dp - exact) / exact);
  return std::abs(dp - exact) / exact;
}

TEST(Porous, ErgunPressureDropModelA) {
  // Target: within 1 %. With the series face value of K_pf the viscous
  // drop is exact; what remains are the inertial (Bernoulli) and viscous
  // stresses at the two bed faces, which cancel to < 1e-6 here.
  EXPECT_LT(porous_pressure_drop_error(VansModel::A), 0.01);
}
TEST(Porous, ErgunPressureDropModelB) { EXPECT_LT(porous_pressure_drop_error(VansModel::B), 0.01); }

// Box 1 m × 1 m (2-D, gravity along −y), packed square in the middle.
testing::Case hydro_case(VansModel model, bool open_top) {
  testing::Case c;
  const int n = 32;
  c.grid = grid::Grid::uniform({0, 0, 0}, {1, 1, 1.0 / n}, {n, n, 1});
  c.cfg.model = model;
  c.cfg.pressure = PressureForm::total;
  c.cfg.gravity = {0, -9.81, 0};
  c.cfg.rho_f = 1000.0;
  c.cfg.nu_f = 1e-6;
  for (int s = 0; s < 4; ++s) c.cfg.bc[s].type = BcType::wall;
  if (open_top) c.cfg.bc[3].type = BcType::atmosphere;
  c.cfg.bc[4].type = BcType::slip;
  c.cfg.bc[5].type = BcType::slip;
  c.cfg.dt = 1e-2;
  return c;
}

void hydrostatic_check(VansModel model, bool open_top) {
  testing::Case c = hydro_case(model, open_top);
  auto s = testing::make_solver(c);
  const double rho = c.cfg.rho_f, g = 9.81, a_bed = 0.45;
  const double K = beta_ergun(a_bed, rho * c.cfg.nu_f, rho, 2e-3, 0.0) / (model == VansModel::A ? 1.0 : a_bed);
  auto in_bed = [](const core::Vec3& x) { return x.x > 0.25 && x.x < 0.75 && x.y > 0.0 && x.y < 0.5; };
  testing::for_cells(*s, s->alpha_f(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = in_bed(x) ? a_bed : 1.0;
  });
  testing::for_cells(*s, s->K_pf(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = in_bed(x) ? K : 0.0;
  });
  if (model == VansModel::B) {
    // Model B, total pressure: F^B_pf carries the buoyancy reaction −ρ_f V_p g
    // of the fixed particles (docs/theory/vans.md §3.3), i.e. f_exp = ρ_f α_p g per volume.
    testing::for_cells(*s, s->f_exp(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
      v(i, j, k, 1) = rho * (1.0 - (in_bed(x) ? a_bed : 1.0)) * (-g);
    });
  }
  s->sync();
  for (int k = 0; k < 20; ++k) s->step();
  double umax = 0.0;
  for (int d = 0; d < 2; ++d)
    testing::for_faces(*s, d, [&](double& u, const core::Vec3&, int, int, int, int) { umax = std::max(umax, std::abs(u)); });
  // Target: spurious velocity below 1e-10 m/s.
  EXPECT_LT(umax, 1e-10) << "model " << (model == VansModel::A ? 'A' : 'B') << " open top " << open_top;
  // The reported total pressure is hydrostatic, p(y) = p_top + ρ g (H − y),
  // with p_top = 0 at the atmosphere; in the closed box up to a constant.
  grid::BlockField<double> p(std::vector<grid::IndexBox>{s->box(0)}, 1, 1);
  s->pressure(p);
  const auto pv = p.view(0);
  const double H = 1.0;
  const double off = open_top ? 0.0 : pv(0, 0, 0) - rho * g * (H - s->grid().centre(1, 0));
  double perr = 0.0;
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 32; ++i)
      perr = std::max(perr, std::abs(pv(i, j, 0) - off - rho * g * (H - s->grid().centre(1, j))));
  EXPECT_LT(perr, 1e-6 * rho * g * H);
}

TEST(Porous, HydrostaticRestModelA) {
  hydrostatic_check(VansModel::A, false);
  hydrostatic_check(VansModel::A, true);
}
TEST(Porous, HydrostaticRestModelB) {
  hydrostatic_check(VansModel::B, false);
  hydrostatic_check(VansModel::B, true);
}

TEST(Porous, TimeVaryingVoidFractionConservesMass) {
  // α_f(x, y, t) = 0.7 + 0.2 sin(2πx) sin(2πy) sin(ωt) in a closed box; the
  // fluid must move so that ∂α/∂t + ∇·(α u) = 0 in every cell.
  const double om = 20.0;
  for (int variant = 0; variant < 3; ++variant) {
    const VansModel model = variant == 1 ? VansModel::B : VansModel::A;
    testing::Case c = hydro_case(model, false);
    c.cfg.gravity = {0, 0, 0};
    c.cfg.nu_f = 1e-3;
    c.cfg.dt = 2e-3;
    // Variant 2: the PFMG hierarchy serves 5 operator changes (lagged setup).
    if (variant == 2) c.cfg.pressure_solver.max_setup_age = c.cfg.momentum_solver.max_setup_age = 5;
    auto s = testing::make_solver(c);
    double worst = 0.0, rate = 0.0;
    for (int k = 0; k < 30; ++k) {
      const double t1 = s->time() + c.cfg.dt;
      testing::for_cells(*s, s->alpha_f(), [&](auto& v, const core::Vec3& x, int, int i, int j, int kk) {
        v(i, j, kk) = 0.7 + 0.2 * std::sin(2 * M_PI * x.x) * std::sin(2 * M_PI * x.y) * std::sin(om * t1);
      });
      testing::for_cells(*s, s->dalpha_dt(), [&](auto& v, const core::Vec3& x, int, int i, int j, int kk) {
        v(i, j, kk) = 0.2 * om * std::sin(2 * M_PI * x.x) * std::sin(2 * M_PI * x.y) * std::cos(om * t1);
        rate = std::max(rate, std::abs(v(i, j, kk)));
      });
      s->step();
      worst = std::max(worst, s->max_continuity_error());
    }
    std::printf("time-varying alpha, model %c%s: max |dα/dt + div(α u)| = %.3e 1/s (max |dα/dt| %.3g 1/s), %lld setups in 30 steps\n",
                model == VansModel::A ? 'A' : 'B', variant == 2 ? " lagged setup" : "", worst, rate,
                static_cast<long long>(s->pressure_solver().setups()));
    if (variant == 2) {
      EXPECT_LE(s->pressure_solver().setups(), 7);
    }
    // Pressure solver relative tolerance 1e-10: the residual is that fraction
    // of the source, with a margin of 100 for the max-norm over cells.
    EXPECT_LT(worst, 1e-8 * rate);
  }
}

}  // namespace
}  // namespace gf::cfd

namespace gf::cfd {
namespace {

TEST(Porous, OutletKeepsContinuityWithNonUniformOutflow) {
  // Inlet with a tangential component, a baffle, a bed with varying α_f and an
  // outlet: the projected outlet velocities must keep every cell, the outlet
  // cells included, mass-conserving from step to step.
  testing::Case c;
  const int n = 32;
  c.grid = grid::Grid::uniform({0, 0, 0}, {1, 1, 1.0 / n}, {n, n, 1});
  c.cfg.rho_f = 1.0;
  c.cfg.nu_f = 0.01;
  c.cfg.gravity = {0, 0, 0};
  c.cfg.bc[0].type = BcType::inlet;
  c.cfg.bc[0].velocity = {0.5, 0.2, 0};
  c.cfg.bc[1].type = BcType::outlet;
  c.cfg.bc[2].type = c.cfg.bc[3].type = BcType::wall;
  c.cfg.bc[4].type = c.cfg.bc[5].type = BcType::slip;
  c.cfg.solid = {grid::IndexBox{{20, 0, 0}, {24, 10, 1}}};
  c.cfg.dt = 0.01;
  c.blocks = {2, 2, 1};
  auto s = testing::make_solver(c);
  testing::for_cells(*s, s->alpha_f(), [&](auto& v, const core::Vec3& x, int, int i, int j, int k) {
    v(i, j, k) = (x.x > 0.3 && x.x < 0.6 && x.y < 0.4) ? 0.5 + 0.2 * x.x : 1.0;
  });
  s->sync();
  double worst = 0.0;
  for (int k = 0; k < 30; ++k) {
    s->step();
    worst = std::max(worst, s->max_continuity_error());
  }
  // Relative pressure tolerance 1e-10 of a right-hand side of order U/Δx = 16 1/s.
  EXPECT_LT(worst, 1e-7);
}

}  // namespace
}  // namespace gf::cfd
