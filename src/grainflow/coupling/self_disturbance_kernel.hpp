// gf::coupling self-induced disturbance correction (option
// [coupling] self_disturbance_correction): when cells are comparable to the
// particle, the fluid velocity, pressure gradient and void fraction seen at a
// particle contain the particle's own two-way-coupling disturbance. The
// undisturbed values are recovered from a steady Stokes estimate of that
// disturbance, u_self = G F_fluid with F_fluid = −F_p the force the particle
// puts on the fluid:
//  * velocity: Esmaily & Horwitz (2018, J. Comput. Phys., arXiv:1711.08084) treat the host cell
//    as a body dragged by the feedback force; on isotropic grids their scheme reduces to dividing the
//    Stokes drag by 1 − 0.75 d_p/Δx, i.e. G = 1/(4π μ_f Δx). For a finite-Re law the slip solves
//    w_u = w_d/(1 − K_p(|w_u|) G), as Horwitz & Mani extend the scheme to Schiller–Naumann drag
//    (arXiv:1703.06966). With the Gaussian kernel (void_fraction = "diffusion", width b) the disturbance is
//    a regularised Stokeslet, whose centre value is G = 1/(3 π^{3/2} μ_f b) (derived here, the idea of
//    Evrard, Denner & van Wachem 2020), weakened at finite Re by the Oseen factor φ and interpolated back to
//    the particle exactly for its profile (self_disturbance_interp_factor); the particle's own moving volume adds
//    the continuity flow (V_p g/3) w_u (undisturbed_slip's s_3). Transient terms are not included.
//  * pressure gradient: the Stokeslet's own ∇p at its centre is F_fluid g/3 with g the kernel density
//    there (derived: ∇²p = ∇·f, isotropy), e.g. −F_p/(3 V_cell) for a one-cell deposit: the 11 % of the
//    drag at V_cell/V_p = 3.
//  * void fraction: the kernel estimate of the solid fraction includes the particle itself with weight
//    V_p g; removing it leaves an unbiased estimate of the other particles' fraction.
// Docs: docs/models/forces/self_disturbance.md.
#pragma once

#include <cmath>

#include "grainflow/core/vec3.hpp"
#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling {

inline constexpr double kSelfDisturbanceMaxKG = 0.9;  // K_p G beyond this is clipped (the estimate breaks down)

// G of Esmaily & Horwitz (2018), isotropic form: 1 − K_p G = 1 − 0.75 d_p/Δx for Stokes drag [m/(N s)].
GF_HD inline double self_disturbance_G_cell(double mu_f, double dx) { return 1.0 / (4.0 * drag::kPi * mu_f * dx); }
// G of a Gaussian-regularised Stokeslet exp(−r²/b²) at its centre: ∫ (I + r̂r̂)/(8πμr) g dV = 1/(3π^{3/2} μ b).
GF_HD inline double self_disturbance_G_gaussian(double mu_f, double b) {
  return 1.0 / (3.0 * drag::kPi * std::sqrt(drag::kPi) * mu_f * b);
}
// Kernel density at the centre of the Gaussian exp(−r²/b²), normalised: 1/(π^{3/2} b³) [1/m^3].
GF_HD inline double self_disturbance_g_gaussian(double b) { return 1.0 / (drag::kPi * std::sqrt(drag::kPi) * b * b * b); }

// Oseen factor φ(Re_b) = u_∥(Re_b)/u_∥(0) of a Gaussian force blob of width b moving at V, Re_b = V b/ν
// (self_disturbance.cpp; Chandran, Evrard & van Wachem 2025's finite-Re extension, derived for the Gaussian).
// oseen_factor interpolates a table (linear in log Re_b, 1e-3 … 1e5, ∝ 1/Re_b beyond); _exact integrates.
double oseen_factor(double re_b);
double oseen_factor_exact(double re_b);

// Effective Gaussian width [m] of the disturbance the particle sees (derived, leading order in Δx²): the
// deposit kernel's per-axis variance s_k² (Gaussian exp(−r²/b²): b²/2) plus, per axis d, trilinear
// interpolation back to the particle t_d(1 − t_d)Δ_d², and the centre↔face averaging of the staggered
// velocity and force (Δ²/4 each, along the force's axis only: spread over the three axes here), less the
// discrete Laplacian's anti-smoothing Δ²/10 (angle average of Σ k̂_i⁴ Δ²k²/12). Isotropic approximation:
// b_eff = √(2 s̄²) with s̄² the mean of the three axes.
GF_HD inline double self_disturbance_b_eff(double s_kernel2, const double t[3], const double dx[3]) {
  double s2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double h2 = dx[d] * dx[d];
    s2 += s_kernel2 + t[d] * (1.0 - t[d]) * h2 + h2 / 6.0 - h2 / 10.0;  // (Δ²/4 + Δ²/4)/3 = Δ²/6 per axis
  }
  return std::sqrt(2.0 * s2 / 3.0);
}

// Trilinear interpolation of the disturbance back to the particle, exact for a Gaussian profile
// exp(−κ_d r_d²/b²) along each axis d (the kernel width b, nodes at −t_d Δ_d and (1 − t_d) Δ_d, a_d = Δ_d²/b²):
// Π_d [(1 − t_d) e^{−κ_d a_d t_d²} + t_d e^{−κ_d a_d (1 − t_d)²}] (derived here; replaces the second-moment
// t(1 − t)Δ² of b_eff for the velocity, which at Δ ≈ b gives only half the corner-to-centre difference the
// solver shows). The profile of the self-induced velocity across the slip: at Re_b ≫ 1 the wake is the
// force's line integral, the transverse Gaussian of the kernel itself (κ = 1), and along the slip an erf that
// is straight through the particle (κ = 0); at Re_b → 0 the regularised Stokeslet u(0)(1 − 0.4 r⊥²/b²
// − 0.2 r∥²/b²) (derived: curvature ∫ k_x² (1 − k̂_z²) e^{−k²b²/4}/k² d³k over the centre value). Blended by
// the Oseen factor φ (1 at Stokes, → 0 inviscid): κ⊥ = 1 − 0.6 φ, κ∥ = 0.2 φ, and per axis by the direction
// cosine ŵ_d of the slip: κ_d = (1 − ŵ_d²) κ⊥ + ŵ_d² κ∥.
GF_HD inline double gaussian_interp_factor(const double t[3], const double a[3], const double kappa[3]) {
  double f = 1.0;
  for (int d = 0; d < 3; ++d) {
    const double k = kappa[d] * a[d];
    f *= (1.0 - t[d]) * std::exp(-k * t[d] * t[d]) + t[d] * std::exp(-k * (1.0 - t[d]) * (1.0 - t[d]));
  }
  return f;
}
GF_HD inline double self_disturbance_interp_factor(const double t[3], const double a[3], const core::Vec3& w_hat,
                                                   double phi) {
  const double k_perp = 1.0 - 0.6 * phi, k_par = 0.2 * phi;
  const double c[3] = {w_hat.x * w_hat.x, w_hat.y * w_hat.y, w_hat.z * w_hat.z};
  const double kappa[3] = {(1.0 - c[0]) * k_perp + c[0] * k_par, (1.0 - c[1]) * k_perp + c[1] * k_par,
                           (1.0 - c[2]) * k_perp + c[2] * k_par};
  return gaussian_interp_factor(t, a, kappa);
}

// Undisturbed slip w_u = w_d/(1 + s_3 − K(|w_u|) G) by fixed-point iteration (K grows slower than |w|: a
// contraction for K G < 1); K_of(|w|) is the drag law's K_p [kg/s]. Returns w_u; kg_out receives K G.
// s_3 = V_p g/3 is the particle's own volume displacement: the particle's solid-fraction kernel s = V_p × kernel
// moving through the fluid makes ∂α_f/∂t ≠ 0, and continuity (∂α_f/∂t + ∇·(α_f u) = 0) answers with the
// potential flow u' = ∇φ, ∇²φ = w_u·∇s, whose centre value for an isotropic kernel is (w_u·∇)∇χ = (s(0)/3) w_u
// (∇²χ = s). It is exact for the linearised equations at any Re (a potential flow solves Stokes and Oseen with
// the pressure) and raises the slip the particle sees by s(0)/3 (derived here; docs/models/forces/
// self_disturbance.md "Volume displacement"). At Stokes Re it is (d_p/b)²/18 of K G, at Re_b ~ 10³ as large.
template <class KOf>
GF_HD inline core::Vec3 undisturbed_slip(const core::Vec3& w_d, double G, KOf&& K_of, double* kg_out = nullptr,
                                         double s_3 = 0.0) {
  core::Vec3 w = w_d;
  double kg = 0.0;
  for (int it = 0; it < 100; ++it) {
    kg = K_of(core::norm(w)) * G;
    if (kg > kSelfDisturbanceMaxKG) kg = kSelfDisturbanceMaxKG;
    const core::Vec3 w_new = w_d / (1.0 + s_3 - kg);
    const double change = core::norm(w_new - w);
    w = w_new;
    if (change <= 1e-14 * core::norm(w) + 1e-300) break;
  }
  if (kg_out) *kg_out = kg;
  return w;
}

// ∇p without the particle's own Stokeslet: ∇p_u = ∇p_d − F_fluid g/3 = ∇p_d + F_p g/3.
GF_HD inline core::Vec3 undisturbed_grad_p(const core::Vec3& grad_p_d, const core::Vec3& F_p, double g) {
  return grad_p_d + (g / 3.0) * F_p;
}

// α_f without the particle's own volume: α_u = min(1, α_d + V_p g).
GF_HD inline double undisturbed_alpha(double alpha_d, double V_p, double g) {
  const double a = alpha_d + V_p * g;
  return a < 1.0 ? a : 1.0;
}

}  // namespace gf::coupling
