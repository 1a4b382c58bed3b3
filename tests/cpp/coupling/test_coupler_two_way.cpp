// Two-way coupling through the VANS solver (cfd_dem_coupler.hpp): a sphere launched through water at rest
// in a periodic box without gravity. The exchange itself balances to round-off (test_impulse_balance.cpp);
// what this test bounds is the total momentum ρ_f ∫ α_f u dV + m_p v_p, which the fluid solver does not
// conserve exactly: its momentum form is non-conservative (α_f ∂u/∂t, so u ∂α_f/∂t is not a momentum source;
// convection Σ F u − u_P Σ F), and it starts with a BDF1 step. Measured 0.53 % of the initial momentum for
// both schemes (was 0.54 % explicit and more implicit before the coupler handed the particles the fluid's
// implicit response); bound 1 %.
#include <gtest/gtest.h>

#include <cmath>

#include "coupling_test_util.hpp"
#include "grainflow/coupling/cfd_dem_coupler.hpp"

using namespace gf;
using namespace gf::coupling;
using namespace gf::coupling::test;

namespace {
double run(CouplingScheme scheme, double& v_end, double& P_f_over_P0) {
  parallel::Comm comm;
  const double d = 1e-3, Vp = kPi * d * d * d / 6.0, h = std::cbrt(15.0 * Vp);
  const int n = 8;
  const auto g = grid::Grid::uniform({0, 0, 0}, {n * h, n * h, n * h}, {n, n, n});
  const auto dc = parallel::Decomposition::uniform(g, {true, true, true}, {1, 1, 1}, 1);
  dem::DemConfig dcfg;
  dcfg.dt = 1e-4;
  dcfg.gravity = {0, 0, 0};
  dcfg.materials = dem::Materials({{"glass", kRhoP, 2149.4e6, 0.3}}, {{0, 0, 0.9, 0.3, 0.0}});
  dcfg.allow_large_dt = true;  // single sphere, no contacts
  dem::DemSolver dem(dcfg, dc, comm);
  const double m_p = kRhoP * Vp, v0 = 0.05;
  dem.particles().add(0, 0, d / 2, m_p, {0.43 * n * h, 0.51 * n * h, 0.47 * n * h}, {v0, 0, 0}, {});
  dem.setup();
  cfd::VansConfig fc = water_config(cfd::VansModel::B, cfd::BcType::periodic);
  const int N = 5;
  fc.dt = N * dcfg.dt;
  cfd::VansSolver fluid(dc, comm, fc);
  CouplerConfig cfg;
  cfg.drag = drag::DragLaw::schiller_naumann;
  cfg.forces = make_force_set(cfd::VansModel::B, cfd::PressureForm::modified, {"drag", "buoyancy"}, true, false);
  cfg.fluid = {kRhoF, kMu, {0, 0, 0}};
  cfg.deposition = {VoidFractionModel::trilinear, 0.0, d / 2};
  cfg.coupling_interval = N;
  cfg.scheme = scheme;
  cfg.two_way = true;
  CfdDemCoupler cp(cfg, dc, comm, dem, &fluid);
  const double V_box = std::pow(n * h, 3);
  const double P0 = m_p * v0;
  double worst = 0.0, P_f = 0.0;
  for (int k = 0; k < 200; ++k) {  // 0.1 s ≈ 2.4 particle relaxation times m_p/(3π μ d)
    cp.step();
    P_f = kRhoF * V_box * fluid.mean_superficial_velocity(0);
    const double P_p = m_p * dem.particles().v[0].x;
    worst = std::max(worst, std::abs(P_f + P_p - P0) / P0);
  }
  v_end = dem.particles().v[0].x / v0;
  P_f_over_P0 = P_f / P0;
  return worst;
}
}  // namespace

TEST(CouplerTwoWay, MomentumBalanceInAPeriodicBox) {
  double v, pf;
  const double worst = run(CouplingScheme::explicit_, v, pf);
  std::printf("  two-way explicit: v_p/v0 = %.4g, fluid momentum/P0 = %.4g, worst |dP|/P0 = %.3e\n", v, pf, worst);
  EXPECT_LT(v, 0.5);    // the sphere has given most of its momentum to the fluid
  EXPECT_GT(pf, 0.4);   // and the fluid has it
  EXPECT_LT(worst, 0.01);
  // Implicit K_pf: the particles get the fluid's response K_p Σ w (Û^{n+1} − Û^n), so the same bound holds.
  const double worst_i = run(CouplingScheme::implicit, v, pf);
  std::printf("  two-way implicit: v_p/v0 = %.4g, fluid momentum/P0 = %.4g, worst |dP|/P0 = %.3e\n", v, pf, worst_i);
  EXPECT_LT(worst_i, 0.01);
}
