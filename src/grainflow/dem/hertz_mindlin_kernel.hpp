// Hertz–Mindlin contact with Tsuji-type damping, tangential history spring and
// Coulomb slider, as LIGGGHTS `pair gran model hertz tangential history`
// (limitForce off by default, history updated once per step).
// Equations: docs/theory/contact.md §1.1, §1.3, §1.4, §1.8; docs/models/contact/hertz.md.
// Host/device code: stateless inline functions on plain numbers, no I/O, no
// allocation, no exceptions (STYLE.md §1.2, §3.4). Rolling resistance lives in
// rolling_kernel.hpp; contact_kernel() below combines both for one contact.
#pragma once

#include <cmath>

#include "grainflow/core/vec3.hpp"

// Kernels are inlined into the pair loops whatever the compiler's size
// heuristics say (an out-of-line contact costs a call and spilled results).
#if defined(__GNUC__) && !defined(__CUDACC__)
#define GF_DEM_KERNEL inline __attribute__((always_inline))
#else
#define GF_DEM_KERNEL inline
#endif

namespace gf::dem {

using core::Vec3;

enum class RollingModel { none = 0, epsd2 = 1, epsd = 2, cdt = 3 };
enum class CoulombCap { spring = 0, spring_dashpot = 1 };
enum class FrozenMass { real = 0, infinite = 1 };
// How long a particle pair's contact history (ξ, EPSD/EPSD2 M) lives after the
// contact opens. until_rebuild: LIGGGHTS 3.8 (README F5): kept until the next
// neighbour-list rebuild, so a pair that re-touches before it starts from the
// stale history; at a rebuild only pairs touching at the last force
// evaluation keep theirs. contact: docs/theory/contact.md §1.10 / §1.5, reset as
// soon as the contact opens. Wall histories are reset on separation in both.
enum class HistoryLifetime { until_rebuild = 0, contact = 1 };

// Model options of [dem]; resolved once before the loop (kernels are
// templated on the rolling model and the cap, the rest are multipliers).
struct ContactOptions {
  RollingModel rolling = RollingModel::epsd2;  // [dem] rolling_friction
  bool limit_force = false;                    // [dem] limit_force: clip F_n >= 0 (§1.3)
  bool tangential_damping = true;              // [dem] tangential_damping (§1.4)
  CoulombCap coulomb_cap = CoulombCap::spring; // [dem] coulomb_cap (§1.4)
  bool torsion_torque = false;                 // keep the normal part of ω_rel in rolling (§1.5)
  FrozenMass frozen_mass = FrozenMass::real;   // [dem] frozen_mass (§1.8)
  HistoryLifetime history_lifetime = HistoryLifetime::until_rebuild;  // [dem] history_lifetime (README F5)
  double eta_r = 0.3;                          // [dem] eta_r, EPSD rolling damping ratio [-] (§1.5)
};

// Constants of one type pair, mixed once at set-up (§1.1, §1.2).
struct PairMaterial {
  double E_eff = 0.0;      // E* [Pa]
  double G_eff = 0.0;      // G* [Pa]
  double beta_e = 0.0;     // ln e / sqrt(ln² e + π²) [-], ≤ 0 (§1.3)
  double mu_s = 0.0;       // sliding friction [-]
  double mu_r = 0.0;       // rolling friction [-]
  double kt_over_kn = 0.0; // 8 G* / ((4/3) E*) [-]: k_t = kt_over_kn · k_n
  double gt_over_gn = 0.0; // sqrt(8 G* / (2 E*)) [-] (reference; the kernel evaluates γ_t directly)
  // Products of the leading factors of §1.3/§1.4, formed once; the kernel
  // multiplies them by sqrt(R* δ_n) etc. in the same left-to-right order as
  // the written formulas, so results are bitwise those of the formulas.
  double kn_coef = 0.0;    // (4/3) E* [Pa]
  double sn_coef = 0.0;    // 2 E* [Pa]
  double kt_coef = 0.0;    // 8 G* [Pa]
  double damp_coef = 0.0;  // −2 sqrt(5/6) β_e [-], ≥ 0
};

// c ? a : b, component by component: a select the vectoriser turns into a
// blend (a ternary on whole structs can stay a branch).
GF_HD GF_DEM_KERNEL Vec3 select(bool c, const Vec3& a, const Vec3& b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

inline constexpr double kSqrtFiveSixths = 0.91287092917527685576;  // sqrt(5/6)
inline constexpr double kPi = 3.14159265358979323846;

// β_e of §1.3 from the restitution coefficient e in (0, 1].
inline double restitution_beta(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + kPi * kPi);
}

inline PairMaterial mix_pair_material(double E_i, double nu_i, double E_j, double nu_j, double e, double mu_s,
                                      double mu_r) {
  PairMaterial p;
  p.E_eff = 1.0 / ((1.0 - nu_i * nu_i) / E_i + (1.0 - nu_j * nu_j) / E_j);                          // §1.1
  p.G_eff = 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / E_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / E_j);  // §1.1
  p.beta_e = restitution_beta(e);
  p.mu_s = mu_s;
  p.mu_r = mu_r;
  p.kt_over_kn = 8.0 * p.G_eff / ((4.0 / 3.0) * p.E_eff);
  p.gt_over_gn = std::sqrt(8.0 * p.G_eff / (2.0 * p.E_eff));
  p.kn_coef = (4.0 / 3.0) * p.E_eff;
  p.sn_coef = 2.0 * p.E_eff;
  p.kt_coef = 8.0 * p.G_eff;
  p.damp_coef = -2.0 * kSqrtFiveSixths * p.beta_e;
  return p;
}

// Normal part of one contact (§1.3) plus the tangential coefficients (§1.4).
struct NormalForce {
  double F_n;      // signed normal force on i along n [N]
  double k_n;      // (4/3) E* sqrt(R* δ_n) [N/m]
  double k_t;      // 8 G* sqrt(R* δ_n) [N/m]
  double gamma_t;  // tangential damping coefficient [kg/s]
};

// δ_n > 0 [m], v_n = (v_i − v_j)·n [m/s] (negative on approach), R*, m* [m, kg].
// damp_t is 1 with tangential damping, 0 without; limit_force clips F_n ≥ 0.
GF_HD GF_DEM_KERNEL NormalForce hertz_normal(const PairMaterial& pm, double R_eff, double m_eff, double delta_n, double v_n,
                                      double damp_t, bool limit_force) {
  const double sqrt_rd = std::sqrt(R_eff * delta_n);
  const double S_n = pm.sn_coef * sqrt_rd;                                 // §1.3: 2 E* sqrt(R* δ_n)
  const double k_n = pm.kn_coef * sqrt_rd;                                 // §1.3: (4/3) E* sqrt(R* δ_n)
  const double gamma_n = pm.damp_coef * std::sqrt(S_n * m_eff);            // §1.3, Eq. 4.3
  const double F_el_damped = k_n * delta_n - gamma_n * v_n;                // §1.3, Eq. 4.2
  const double F_n = (limit_force & (F_el_damped < 0.0)) ? 0.0 : F_el_damped;
  NormalForce r;
  r.F_n = F_n;
  r.k_n = k_n;
  // k_t = 8 G* sqrt(R* δ_n) and γ_t = −2 sqrt(5/6) β_e sqrt(k_t m*) (§1.4),
  // evaluated as written (as LIGGGHTS does). Writing them as fixed multiples
  // of k_n and γ_n saves a sqrt but differs in the last bit, and the settling
  // heap of the LIGGGHTS `cluster` case amplifies that to 7e-9 (instead of
  // 8e-16) over 20000 steps.
  r.k_t = pm.kt_coef * sqrt_rd;                                            // §1.4: 8 G* sqrt(R* δ_n)
  r.gamma_t = damp_t * (pm.damp_coef * std::sqrt(r.k_t * m_eff));          // §1.4
  return r;
}

// Tangential history spring, dashpot and Coulomb cap (§1.4, LIGGGHTS
// `tangential history`). v_tc: tangential relative velocity at the contact
// point [m/s]; xi: history displacement [m], updated in place when update is
// true (once per step; false in the set-up evaluation). Returns F_t on i [N].
template <CoulombCap kCap>
GF_HD GF_DEM_KERNEL Vec3 tangential_history(const Vec3& v_tc, const Vec3& n, double k_t, double gamma_t, double mu_s,
                                     double F_n, double dt, bool update, Vec3& xi) {
  if (update) {
    xi += v_tc * dt;                 // §1.4
    xi -= dot(xi, n) * n;            // projection onto the tangent plane, no rescaling
  }
  const double F_max = mu_s * std::fabs(F_n);  // Coulomb limit uses F_n with damping (§1.4)
  // Both branches are evaluated and one is selected (no jumps), so that the
  // batched pair loop vectorises; each selected value is computed exactly as
  // in the branch it stands for.
  if constexpr (kCap == CoulombCap::spring) {
    const Vec3 F_spring = -k_t * xi;                // §1.4, current k_t
    const double F2 = norm2(F_spring);
    const bool slide = F2 > F_max * F_max;          // sliding: cap the spring, no dashpot
    const bool has_xi = norm2(xi) != 0.0;
    // The sqrt is asked for on the sliding side only: a scalar build then
    // evaluates it only when sliding, a vectorised one blends.
    const Vec3 F_cap = F_spring * (slide ? F_max / std::sqrt(F2) : 1.0);
    const Vec3 xi_cap = F_cap * (-1.0 / k_t);
    const Vec3 F_stick = F_spring - gamma_t * v_tc;  // sticking: spring + dashpot
    const Vec3 zero{};
    if (update) xi = select(slide & has_xi, xi_cap, xi);
    return select(slide, select(has_xi, F_cap, zero), F_stick);
  } else {
    // Dissertation Eq. 4.5: the cap acts on spring + dashpot together; the
    // spring is reset so that −k_t ξ − γ_t v_tc equals the capped force.
    const Vec3 F_t = -k_t * xi - gamma_t * v_tc;
    const double F2 = norm2(F_t);
    const bool slide = F2 > F_max * F_max;
    const double ratio = slide ? F_max / std::sqrt(F2) : 1.0;  // (sqrt on the sliding side only)
    const Vec3 xi_cap = (xi + v_tc * (gamma_t / k_t)) * ratio - v_tc * (gamma_t / k_t);
    if (update) xi = select(slide, xi_cap, xi);
    return select(slide, F_t * ratio, F_t);
  }
}

}  // namespace gf::dem
