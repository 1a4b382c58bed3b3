// Tangential history spring and Coulomb cap (docs/theory/contact.md §1.4), rolling
// resistance (§1.5), through the kernel and through the solver.
#include <gtest/gtest.h>

#include <cstdio>

#include "dem_test_util.hpp"

namespace gf::dem::test {
namespace {

// Constant overlap, constant tangential slip velocity: the history spring
// loads linearly until k_t |ξ| reaches μ_s F_n, then the force stays at μ_s F_n
// exactly (the spring is reset to the cap each step, no dashpot while
// sliding), pointing against the slip. While sticking, the LIGGGHTS cap acts
// on the spring only, so spring + dashpot may exceed μ_s F_n by up to γ_t |v_t|.
TEST(DemTangential, ForceSaturatesAtCoulombLimit) {
  const double mu = 0.48, e = 0.84;
  const PairMaterial pm = mix_pair_material(kE, kNu, kE, kNu, e, mu, 0.0);
  ContactFlags fl;
  const double R = 0.5 * kR, m = 0.5 * sphere_mass(kR), delta = 2e-6, dt = 1e-7;
  const Vec3 n{0, 0, 1}, v_rel{0.01, 0, 0};
  Vec3 xi{}, M{};
  bool saturated = false;
  int steps_to_sat = 0;
  for (int k = 0; k < 2000; ++k) {
    const ContactResult c = contact_kernel<RollingModel::none, CoulombCap::spring>(
        pm, fl, R, m, 0.0, n, delta, kR - delta / 2, kR - delta / 2, v_rel, {}, {}, dt, true, xi, M);
    const double Ft = norm(c.F_i - c.F_n * n);
    const double limit = mu * std::fabs(c.F_n);
    const NormalForce nf = hertz_normal(pm, R, m, delta, 0.0, 1.0, false);
    const double k_t = nf.k_t;
    EXPECT_LE(k_t * norm(xi), limit * (1 + 1e-12));               // spring part capped
    EXPECT_LE(Ft, limit + nf.gamma_t * norm(v_rel) * (1 + 1e-12));  // plus at most the dashpot
    EXPECT_LT(c.F_i.x, 0.0);  // opposes the slip
    if (std::fabs(Ft - limit) <= 1e-12 * limit) {
      if (!saturated) steps_to_sat = k;
      saturated = true;
      EXPECT_NEAR(Ft, limit, 1e-12 * limit);
      EXPECT_NEAR(k_t * norm(xi), limit, 1e-12 * limit);
    } else {
      EXPECT_FALSE(saturated) << "the force left the limit while the slip continued";
    }
  }
  EXPECT_TRUE(saturated);
  std::printf("[ tangential ] saturated at mu_s F_n after %d steps\n", steps_to_sat);
  EXPECT_GT(steps_to_sat, 10);
}

// Set-up evaluation (update = false) leaves the history alone.
TEST(DemTangential, SetupEvaluationDoesNotUpdateHistory) {
  const PairMaterial pm = mix_pair_material(kE, kNu, kE, kNu, 0.9, 0.5, 0.01);
  ContactFlags fl;
  Vec3 xi{1e-9, 0, 0}, M{0, 1e-9, 0};
  const Vec3 xi0 = xi, M0 = M;
  contact_kernel<RollingModel::epsd2, CoulombCap::spring>(pm, fl, kR, sphere_mass(kR), 0.0, {0, 0, 1}, 1e-6, kR,
                                                          0.0, {0.1, 0, 0}, {0, 3, 0}, {}, 1e-6, false, xi, M);
  EXPECT_EQ(xi, xi0);
  EXPECT_EQ(M, M0);
}

// Sphere on an incline, rotation locked: it sticks for tan θ < μ_s and slides
// with a = g (sin θ − μ_s cos θ) for tan θ > μ_s (rigid-body Coulomb result).
// 3 % either side of tan θ = μ_s; the sliding acceleration (0.13 m/s²) is
// measured between T/2 and T, after the loading of the tangential spring
// (period ≈ 0.3 ms) has passed, and checked to 2 %.
double incline_velocity(double tan_theta, double mu, double T, double& dx, double& v_half) {
  const double th = std::atan(tan_theta), g = 9.81;
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemConfig cfg = make_config(1e-6, 0.5, mu, 0.0);
  cfg.materials = make_materials(0.5, mu, 0.0, 2);
  cfg.gravity = {g * std::sin(th), 0.0, -g * std::cos(th)};
  DemSolver s(cfg, decomp, comm);
  s.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
  const double m = sphere_mass(kR);
  const double E_eff = kE / (2 * (1 - kNu * kNu));
  const double d_eq = std::pow(m * g * std::cos(th) / (4.0 / 3.0 * E_eff * std::sqrt(kR)), 2.0 / 3.0);
  s.particles().add(0, 0, kR, m, {0, 0, kR - d_eq}, {}, {}, kFixedRotation);
  s.setup();
  s.run(static_cast<std::int64_t>(0.5 * T / cfg.dt));
  v_half = s.particles().v[0].x;
  s.run(static_cast<std::int64_t>(0.5 * T / cfg.dt));
  dx = s.particles().x[0].x;
  EXPECT_EQ(s.particles().omega[0], Vec3{});
  return s.particles().v[0].x;
}

TEST(DemTangential, InclineStartsSlidingAtTanThetaEqualsMu) {
  const double mu = 0.48, T = 0.02, g = 9.81;
  double dx_stick, dx_slide, vh_stick, vh_slide;
  const double v_stick = incline_velocity(0.97 * mu, mu, T, dx_stick, vh_stick);
  const double v_slide_end = incline_velocity(1.03 * mu, mu, T, dx_slide, vh_slide);
  const double v_slide = 2.0 * (v_slide_end - vh_slide);  // a T
  const double th = std::atan(1.03 * mu);
  const double a = g * (std::sin(th) - mu * std::cos(th));
  std::printf("[ incline ] stick: v %.3e m/s dx %.3e m; slide: a_sim %.5f vs %.5f m/s^2 (%.3f %%)\n", v_stick,
              dx_stick, v_slide / T, a, 100 * (v_slide / T / a - 1));
  EXPECT_LT(std::fabs(v_stick), 1e-5);   // sliding would give 0.13 m/s² × 20 ms = 2.6e-3 m/s
  EXPECT_LT(std::fabs(dx_stick), 5e-7);  // spring loading only; sliding would move ½ a T² = 2.5e-5 m
  EXPECT_NEAR(v_slide / T, a, 0.02 * a);
}

// A sphere rolling without slip on a plane under a constant rolling torque
// M_r = μ_r R* F_n (R* = r, F_n = m g; CDT always, EPSD2 once its spring has
// reached the cap, which takes an angle M_r / (k_t r²) ≈ 1e-5 rad):
//   m dv/dt = F_t,   I dω/dt = −c F_t − M_r,   v = c ω (no slip, c = r − δ/2)
//   ⇒ dv/dt = −M_r c / (I + m c²),  stop distance s = v0² / (2 |dv/dt|).
// Tolerance 2 % (the target); the EPSD2 loading phase shifts s by ~1e-6 relative.
double rolling_stop(RollingModel model, double mu_r, double v0, double& predicted) {
  const double g = 9.81;
  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemConfig cfg = make_config(1e-6, 0.5, 0.5, mu_r, model);
  cfg.materials = make_materials(0.5, 0.5, mu_r, 2);
  cfg.gravity = {0.0, 0.0, -g};
  DemSolver s(cfg, decomp, comm);
  s.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
  const double m = sphere_mass(kR), I = 0.4 * m * kR * kR;
  const double E_eff = kE / (2 * (1 - kNu * kNu));
  const double d_eq = std::pow(m * g / (4.0 / 3.0 * E_eff * std::sqrt(kR)), 2.0 / 3.0);
  const double c = kR - 0.5 * d_eq;
  s.particles().add(0, 0, kR, m, {0, 0, kR - d_eq}, {v0, 0, 0}, {0, v0 / c, 0});
  s.setup();
  const double M_r = mu_r * kR * m * g;
  const double a = M_r * c / (I + m * c * c);
  predicted = v0 * v0 / (2 * a);
  const std::int64_t n_max = static_cast<std::int64_t>(3.0 * v0 / a / cfg.dt);
  for (std::int64_t k = 0; k < n_max; ++k) {
    s.step();
    if (s.particles().v[0].x <= 0.0) return s.particles().x[0].x;
  }
  return -1.0;
}

TEST(DemRolling, Epsd2CdtEpsdStopWhereTheTorqueBalancePredicts) {
  const double mu_r = 0.05, v0 = 0.05;
  // EPSD too: its spring is at the limit while rolling, where the viscous term is off.
  for (RollingModel model : {RollingModel::epsd2, RollingModel::cdt, RollingModel::epsd}) {
    double s_pred = 0.0;
    const double s_sim = rolling_stop(model, mu_r, v0, s_pred);
    const char* name = model == RollingModel::epsd2 ? "epsd2" : (model == RollingModel::cdt ? "cdt" : "epsd");
    std::printf("[ rolling %s ] stop at %.5e m vs predicted %.5e m (%.3f %%)\n", name, s_sim, s_pred,
                100 * (s_sim / s_pred - 1));
    EXPECT_NEAR(s_sim, s_pred, 0.02 * s_pred);
  }
}

// Without rolling resistance the same sphere keeps rolling (control).
TEST(DemRolling, NoRollingFrictionKeepsRolling) {
  double s_pred = 0.0;
  EXPECT_LT(rolling_stop(RollingModel::none, 0.05, 0.05, s_pred), 0.0);
}

}  // namespace
}  // namespace gf::dem::test
