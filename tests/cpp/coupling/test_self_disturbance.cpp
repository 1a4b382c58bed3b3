// Self-induced disturbance correction (docs/models/forces/self_disturbance.md).
#include <gtest/gtest.h>

#include <cmath>

#include "coupling_test_util.hpp"
#include "grainflow/coupling/drag/drag_law.hpp"
#include "grainflow/coupling/self_disturbance_kernel.hpp"

using namespace gf;
using namespace gf::coupling;
using namespace gf::coupling::test;

// Esmaily & Horwitz (2018), isotropic grids: the scheme reduces to dividing the Stokes drag by
// 1 − 0.75 Λ, Λ = d_p/Δx (their abstract). Exact algebra: round-off tolerance.
TEST(SelfDisturbance, EsmailyHorwitzIsotropicStokesForm) {
  for (double lambda : {0.1, 0.5, 1.0}) {
    const double d = 1e-3, dx = d / lambda, K = 3 * kPi * kMu * d;
    const core::Vec3 w_d{0.0, 0.0, -0.01};
    double kg = 0;
    const core::Vec3 w_u = undisturbed_slip(w_d, self_disturbance_G_cell(kMu, dx), [&](double) { return K; }, &kg);
    EXPECT_NEAR(kg, 0.75 * lambda, 1e-14);
    EXPECT_NEAR(K * w_u.z, K * w_d.z / (1.0 - 0.75 * lambda), 1e-15 * std::abs(K * w_u.z));
  }
}

// With a finite-Re law the fixed point satisfies w_u (1 − K(|w_u|) G) = w_d (Re_p ≈ 6 here: the Stokes
// estimate of the disturbance is meant for Re_p ≲ 10, Horwitz & Mani).
TEST(SelfDisturbance, NonlinearLawFixedPoint) {
  const double d = 0.3e-3, dx = 5 * d;
  const double G = self_disturbance_G_cell(kMu, dx);
  const core::Vec3 w_d{0.001, 0.0, -0.02};
  auto K_of = [&](double w) { return drag::drag_K(drag::DragLaw::schiller_naumann, {d, w, 1.0, kRhoF, kMu}); };
  double kg = 0;
  const core::Vec3 w_u = undisturbed_slip(w_d, G, K_of, &kg);
  ASSERT_LT(kg, kSelfDisturbanceMaxKG);
  const core::Vec3 back = w_u * (1.0 - K_of(norm(w_u)) * G);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(back[c], w_d[c], 1e-12);
  EXPECT_GT(norm(w_u), norm(w_d));  // the disturbance always hides part of the slip
}

// The Gaussian Stokeslet's centre velocity: u(0) = F/(6πμ) ∫_0^∞ 4π r g(r) dr (angle average of
// (I + r̂r̂)/(8πμr) is (4/3) I/(8πμr)), g = exp(−r²/b²)/(π^{3/2} b³). Midpoint quadrature, 2e5 points:
// error ~ (Δr/b)² / 24 ≈ 1e-10 relative; tolerance 1e-9.
TEST(SelfDisturbance, GaussianStokesletCentreValue) {
  const double b = 2e-3;
  double I = 0;
  const int n = 200000;
  const double rmax = 10 * b, dr = rmax / n;
  for (int k = 0; k < n; ++k) {
    const double r = (k + 0.5) * dr;
    I += 4 * kPi * r * std::exp(-r * r / (b * b)) / (std::pow(kPi, 1.5) * b * b * b) * dr;
  }
  EXPECT_NEAR(I / (6 * kPi * kMu), self_disturbance_G_gaussian(kMu, b), 1e-9 * self_disturbance_G_gaussian(kMu, b));
  // normalisation of g
  double m = 0;
  for (int k = 0; k < n; ++k) {
    const double r = (k + 0.5) * dr;
    m += 4 * kPi * r * r * std::exp(-r * r / (b * b)) * self_disturbance_g_gaussian(b) * dr;
  }
  EXPECT_NEAR(m, 1.0, 1e-9);
}

// Pressure gradient: for a one-cell deposit (g = 1/V_cell) the own ∇p force −V_p ∇p_self is V_p/(3 V_cell)
// of the drag, 1/9 = 11 % at V_cell/V_p = 3; the correction removes exactly that. α_f: the own
// volume is removed, an isolated particle sees α_f = 1.
TEST(SelfDisturbance, PressureGradientAndVoidFraction) {
  const double d = 1e-3, Vp = kPi * d * d * d / 6, Vc = 3 * Vp, g = 1.0 / Vc;
  const core::Vec3 Fp{0.0, 0.0, 1e-6};               // drag on the particle
  const core::Vec3 grad_self = -(g / 3.0) * Fp;      // own Stokeslet: ∇p = F_fluid g/3, F_fluid = −F_p
  const core::Vec3 F_own = -Vp * grad_self;          // pressure-gradient force it would feel
  EXPECT_NEAR(F_own.z / Fp.z, 1.0 / 9.0, 1e-15);
  const core::Vec3 gp = undisturbed_grad_p(grad_self, Fp, g);
  EXPECT_NEAR(norm(gp), 0.0, 1e-20);
  EXPECT_NEAR(undisturbed_alpha(1.0 - Vp / Vc, Vp, g), 1.0, 1e-15);
  EXPECT_EQ(undisturbed_alpha(0.9, 0.5 * Vp, g), std::min(1.0, 0.9 + 0.5 / 3.0));
}

// End to end in evaluate_particle_forces (Model A, modified p): a particle settling at v through fluid at
// rest, seen through its own disturbance (u_d = G F_fluid, α_d = 1 − V_p g, ∇p_d = F_fluid g/3), gets back
// the undisturbed drag K(|v|)(0 − v), α_f = 1 and ∇p = 0 (fixed point to 1e-12 relative).
#include "grainflow/coupling/particle_forces.hpp"
TEST(SelfDisturbance, EvaluateForcesRecoversTheUndisturbedState) {
  dem::ParticleStore p;
  const double d = 0.2e-3, dx = 4 * d;
  const core::Vec3 v{0.0, 0.0, -0.01};  // Re_p = 2
  p.add(0, 0, d / 2, 1.0, {0.01, 0.01, 0.01}, v, {});
  const auto law = drag::DragLaw::schiller_naumann;
  const double K = drag::drag_K(law, {d, 0.01, 1.0, kRhoF, kMu});
  const core::Vec3 Fp = K * (core::Vec3{} - v);  // true drag on the particle
  SelfDisturbanceFactors sd;
  sd.G = {self_disturbance_G_cell(kMu, dx)};
  sd.g = {1.0 / (dx * dx * dx)};
  sd.b = {4.0 * dx / (3.0 * std::sqrt(kPi))};
  const double Vp = kPi * d * d * d / 6;
  FluidAtParticles fl;
  const double phi = oseen_factor(norm(v) * sd.b[0] * kRhoF / kMu);  // Re_b ≈ 6: the Oseen disturbance
  EXPECT_LT(phi, 0.8);
  // The disturbance seen: the Oseen-weakened Stokeslet of −F_p and the own volume displacement (s(0)/3) w_u, w_u = −v.
  fl.u = {sd.G[0] * phi * (-1.0 * Fp) + (Vp * sd.g[0] / 3.0) * (-1.0 * v)};
  fl.alpha_f = {1.0 - Vp * sd.g[0]};
  fl.grad_p = {(sd.g[0] / 3.0) * (-1.0 * Fp)};
  fl.div_tau = {core::Vec3{}};
  const FluidProperties fp{kRhoF, kMu, {0, 0, -kG}};
  const auto fs = make_force_set(cfd::VansModel::A, cfd::PressureForm::modified,
                                 default_forces(cfd::VansModel::A, cfd::PressureForm::modified, true), true, false);
  ParticleFluidForces out;
  evaluate_particle_forces(p, fl, law, fs, fp, out, &sd);
  EXPECT_NEAR(norm(out.u_seen[0]), 0.0, 1e-12 * norm(v));
  EXPECT_NEAR(out.K_p[0], K, 1e-12 * K);
  EXPECT_EQ(out.alpha_used[0], 1.0);
  const core::Vec3 expect_local = -kRhoF * Vp * fp.g;  // only Archimedes remains: own ∇p removed
  EXPECT_NEAR(norm(out.F_local[0] - expect_local), 0.0, 1e-12 * norm(Fp));
  // Without the correction the drag is too small by the self-induced velocity (KG = 0.75 Λ·(1 + 0.15 Re^0.687)).
  ParticleFluidForces raw;
  evaluate_particle_forces(p, fl, law, fs, fp, raw);
  EXPECT_LT(norm(raw.F_exchanged[0]), 0.95 * norm(Fp));
}

// Oseen factor (self_disturbance.cpp) against an independent 2-D midpoint quadrature of the Fourier integral
// ∫∫ κ² e^{−κ²/4} (1 − c²)/(κ² + Re² c²) dκ dc (no closed form used), normalised by its Re = 0 value; the
// table (linear in log Re) within 2e-3 of the exact integral, φ(0) = 1, φ decreasing, Stokes limit φ ≈ 1 − O(Re).
TEST(SelfDisturbance, OseenFactorAgainstDirectQuadrature) {
  auto direct = [](double re) {
    const int nk = 6000, nc = 400;
    const double kmax = 14.0, hk = kmax / nk, hc = 2.0 / nc;
    double s = 0.0;
    for (int i = 0; i < nk; ++i) {
      const double k = (i + 0.5) * hk;
      for (int j = 0; j < nc; ++j) {
        const double c = -1.0 + (j + 0.5) * hc;
        s += k * k * std::exp(-0.25 * k * k) * (1.0 - c * c) / (k * k + re * re * c * c);
      }
    }
    return s * hk * hc;
  };
  const double i0 = direct(0.0);
  EXPECT_NEAR(i0, 4.0 / 3.0 * std::sqrt(kPi), 1e-5);  // ∫ e^{−κ²/4} dκ · 4/3 (midpoint in c: h_c²/6 = 4e-6)
  EXPECT_DOUBLE_EQ(oseen_factor(0.0), 1.0);
  double last = 1.0;
  for (double re : {0.01, 0.1, 1.0, 3.0, 10.0, 30.0, 100.0}) {
    // The midpoint rule in c resolves the peak of width κ/Re about c = 0 only for Re ≲ 30 (h_c = 0.005):
    // 1e-3 there, 1e-2 at Re = 100.
    const double ref = direct(re) / i0;
    EXPECT_NEAR(oseen_factor_exact(re), ref, (re > 30.0 ? 1e-2 : 1e-3) * ref + 1e-5) << re;
    EXPECT_NEAR(oseen_factor(re), oseen_factor_exact(re), 2e-3 * ref) << re;
    EXPECT_LT(oseen_factor(re), last);
    last = oseen_factor(re);
  }
  EXPECT_NEAR(oseen_factor(0.01), 1.0, 0.01);
  EXPECT_GT(oseen_factor(1e4), 0.0);
}

// The volume-displacement term of the correction (undisturbed_slip's s_3 = V_p g/3) against the fluid solver
// itself: a Gaussian solid-fraction blob s = V_p exp(−r²/b²)/(π^{3/2} b³) moving at v through water at rest
// (α_f = 1 − s, ∂α_f/∂t = v·∇s sampled at the cell centres, no force) makes the solver's projection answer with
// the potential flow of continuity, u(X) = −(s(0)/3) v at the blob centre (derived in self_disturbance_kernel.hpp).
// One short step (ν Δt/b² = 9e-4: viscosity has not acted yet) in a periodic box of 8 b, b = 3 Δx; the particle
// at a cell centre, so u is read without interpolation. The correction evaluates s(0) = V_p g with the kernel
// density g of the mesh-widened b_eff (t = 0 here): that value is the reference. Measured (2026-12-15): the
// solver gives 0.888, 0.917, 0.961 of the continuum −(s(0)/3) v at b/Δx = 1.7, 2, 3 (a second-order
// 1 − 0.33 (Δx/b)²), the b_eff value 0.935, 0.952, 0.978: within 1.7 % at b/Δx = 3 (b_eff takes half the loss).
// Tolerance 3 %: that model difference plus O(s(0)) = 1 % from α_f ≠ 1 in ∇·(α_f u); a missing ∂α/∂t or a
// wrong sign gives −100 % or −200 %.
TEST(SelfDisturbance, VolumeDisplacementFlowOfTheSolver) {
  parallel::Comm comm;
  const int n = 24;
  const double b = 1e-3, dx = b / 3.0, L = n * dx;
  const auto g = grid::Grid::uniform({0, 0, 0}, {L, L, L}, {n, n, n});
  const auto dc = parallel::Decomposition::uniform(g, {true, true, true}, {1, 1, 1}, 1);
  cfd::VansConfig fc = water_config(cfd::VansModel::A, cfd::BcType::periodic);
  fc.dt = 1e-4;
  cfd::VansSolver fluid(dc, comm, fc);
  const double s0 = 0.01;  // s(0) [-]: V_p = s0 π^{3/2} b³
  const double Vp = s0 * kPi * std::sqrt(kPi) * b * b * b;
  const core::Vec3 X{(n / 2 + 0.5) * dx, (n / 2 + 0.5) * dx, (n / 2 + 0.5) * dx}, v{0.0, 0.0, -0.05};
  auto& a = fluid.alpha_f();
  auto& r = fluid.dalpha_dt();
  const auto av = a.view(0), rv = r.view(0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const core::Vec3 e{(i + 0.5) * dx - X.x, (j + 0.5) * dx - X.y, (k + 0.5) * dx - X.z};
        const double s = s0 * std::exp(-dot(e, e) / (b * b));
        av(i, j, k) = 1.0 - s;
        rv(i, j, k) = dot(v, -2.0 / (b * b) * e) * s;  // ∂α/∂t = v·∇s of s(x − X(t))
      }
  fluid.step();
  grid::BlockField<double> U(dc.local_boxes(comm.rank()), 1, 3, 0.0);
  fluid.cell_velocity(U);
  const double u_z = U.view(0)(n / 2, n / 2, n / 2, 2);
  const double t[3] = {0, 0, 0}, h[3] = {dx, dx, dx};
  const double s3 = Vp * self_disturbance_g_gaussian(self_disturbance_b_eff(0.5 * b * b, t, h)) / 3.0;
  const double expect = -s3 * v.z;  // upward: the fluid fills in behind the falling particle
  EXPECT_NEAR(u_z, expect, 0.03 * std::abs(expect)) << "u_z = " << u_z << ", -(V_p g/3) v = " << expect
                                                    << ", continuum " << -(s0 / 3.0) * v.z;
  EXPECT_GT(u_z, 0.9 * (-(s0 / 3.0) * v.z));  // and within 10 % of the continuum value
  EXPECT_NEAR(U.view(0)(n / 2, n / 2, n / 2, 0), 0.0, 1e-9 * std::abs(expect));
}

// The interpolation factor's profile curvatures (self_disturbance_interp_factor): the regularised Stokeslet of
// a Gaussian blob exp(−r²/b²), u_z = ∫ (1 − k̂_z²) e^{−k²b²/4}/(μ k²) e^{ik·x} d³k/(2π)³, falls off as
// u(0)(1 − κ⊥ r²/b²) across and (1 − κ∥ z²/b²) along the force with κ⊥ = 0.4, κ∥ = 0.2 (derived in closed form).
// Independent check: 2-D midpoint quadrature in (k, cos θ) of the profile at r = 0.02 b (the ϕ integral is the
// Bessel J0 across, a cosine along), κ = (1 − u(r)/u(0)) b²/r²; tolerance 1e-3 (quadrature and the O(r²/b²)
// next term, 4e-4 · O(1)). At Re_b ≫ 1 the wake's transverse profile is the kernel's own Gaussian (κ⊥ = 1,
// the line integral of the force), and the factor must reproduce trilinear interpolation of that Gaussian.
TEST(SelfDisturbance, InterpolationFactorProfiles) {
  auto profile = [](double x, bool along) {
    const int nk = 4000, nc = 400;
    const double kmax = 16.0;
    double s = 0.0;
    for (int a = 0; a < nk; ++a) {
      const double k = (a + 0.5) * kmax / nk;
      for (int c_i = 0; c_i < nc; ++c_i) {
        const double c = -1.0 + (c_i + 0.5) * 2.0 / nc;
        const double ph = along ? std::cos(k * x * c) : std::cyl_bessel_j(0.0, k * x * std::sqrt(1.0 - c * c));
        s += ph * (1.0 - c * c) * std::exp(-0.25 * k * k);
      }
    }
    return s;
  };
  const double r = 0.02;
  const double u0 = profile(0.0, false);
  EXPECT_NEAR((1.0 - profile(r, false) / u0) / (r * r), 0.4, 1e-3);
  EXPECT_NEAR((1.0 - profile(r, true) / u0) / (r * r), 0.2, 1e-3);
  // φ = 0 (inviscid), slip along z: x and y interpolate the Gaussian exp(−r⊥²/b²) exactly, z not at all.
  const double b = 1.0, h = 0.8, t[3] = {0.3, 0.5, 0.7}, a[3] = {h * h / (b * b), h * h / (b * b), h * h / (b * b)};
  double expect = 1.0;
  for (int d = 0; d < 2; ++d) {
    const double x0 = -t[d] * h, x1 = (1.0 - t[d]) * h;
    expect *= (1.0 - t[d]) * std::exp(-x0 * x0 / (b * b)) + t[d] * std::exp(-x1 * x1 / (b * b));
  }
  EXPECT_NEAR(self_disturbance_interp_factor(t, a, {0, 0, 1}, 0.0), expect, 1e-15);
  const double t0[3] = {0, 0, 0};
  EXPECT_EQ(self_disturbance_interp_factor(t0, a, {0, 0, 1}, 0.3), 1.0);  // on a node: no interpolation loss
}

// The Gaussian-kernel path of evaluate_particle_forces (interpolation factor, viscous mesh widening, own
// volume flow, α_f from the interpolated kernel), two particles at different positions in the cell so that
// the per-particle data are indexed apart: each, seen through the disturbance the model predicts for it, gets
// back the undisturbed drag, α_f = 1 and ∇p = 0 (round-off: 1e-12).
TEST(SelfDisturbance, GaussianPathRecoversTheUndisturbedState) {
  dem::ParticleStore p;
  const double d = 1e-3, b = 2 * d, h = 1.2 * b;
  const core::Vec3 v[2] = {{0.0, 0.0, -0.1}, {0.02, 0.0, -0.12}};  // Re_p ≈ 100
  p.add(0, 0, d / 2, 1.0, {0.01, 0.01, 0.01}, v[0], {});
  p.add(1, 0, d / 2, 1.0, {0.02, 0.01, 0.01}, v[1], {});
  const auto law = drag::DragLaw::schiller_naumann;
  const double Vp = kPi * d * d * d / 6;
  SelfDisturbanceFactors sd;
  const double t[2][3] = {{0.0, 0.0, 0.3}, {0.5, 0.25, 0.8}}, mesh = 0.1 * h * h;
  FluidAtParticles fl;
  core::Vec3 Fp[2];
  for (int i = 0; i < 2; ++i) {
    sd.G.push_back(self_disturbance_G_gaussian(kMu, b));
    sd.g.push_back(self_disturbance_g_gaussian(1.1 * b));
    sd.b.push_back(b);
    for (int k = 0; k < 3; ++k) sd.interp.push_back(t[i][k]);
    for (int k = 0; k < 3; ++k) sd.interp.push_back(h * h / (b * b));
    sd.interp.push_back(mesh);
    const double a[3] = {h * h / (b * b), h * h / (b * b), h * h / (b * b)}, one[3] = {1, 1, 1};
    sd.g_alpha.push_back(self_disturbance_g_gaussian(b) * gaussian_interp_factor(t[i], a, one));
    const core::Vec3 w_u = -1.0 * v[i];  // fluid at rest
    const double K = drag::drag_K(law, {d, norm(w_u), 1.0, kRhoF, kMu});
    Fp[i] = K * w_u;
    const double phi = oseen_factor(norm(w_u) * b * kRhoF / kMu);
    const double I = self_disturbance_interp_factor(t[i], a, w_u / norm(w_u), phi);
    const double G_eff = sd.G[i] / std::sqrt(1.0 + phi * mesh / (b * b)) * phi * I;
    fl.u.push_back(G_eff * (-1.0 * Fp[i]) + (Vp * sd.g[i] / 3.0) * w_u);
    fl.alpha_f.push_back(1.0 - Vp * sd.g_alpha[i]);
    fl.grad_p.push_back((sd.g[i] / 3.0) * (-1.0 * Fp[i]));
    fl.div_tau.push_back({});
  }
  const FluidProperties fp{kRhoF, kMu, {0, 0, -kG}};
  const auto fs = make_force_set(cfd::VansModel::A, cfd::PressureForm::modified,
                                 default_forces(cfd::VansModel::A, cfd::PressureForm::modified, true), true, false);
  ParticleFluidForces out;
  evaluate_particle_forces(p, fl, law, fs, fp, out, &sd);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(norm(out.u_seen[i]), 0.0, 1e-12 * norm(v[i])) << i;
    EXPECT_NEAR(norm(out.F_exchanged[i] - Fp[i]), 0.0, 1e-12 * norm(Fp[i])) << i;
    EXPECT_EQ(out.alpha_used[i], 1.0) << i;
    EXPECT_NEAR(norm(out.F_local[i] + kRhoF * Vp * fp.g), 0.0, 1e-12 * norm(Fp[i])) << i;  // only Archimedes
  }
}
