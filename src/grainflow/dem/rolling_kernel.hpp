// Rolling resistance torques epsd2, epsd and cdt (LIGGGHTS `rolling_friction
// epsd2|epsd|cdt`) and contact_kernel(): one full Hertz–Mindlin contact.
// Equations: docs/theory/contact.md §1.5; docs/models/rolling/{epsd2,epsd,cdt}.md.
// Host/device code: stateless inline functions, no I/O, allocation or exceptions.
#pragma once

#include <algorithm>
#include <cmath>

#include "grainflow/dem/hertz_mindlin_kernel.hpp"

namespace gf::dem {

// EPSD2 (Iwashita & Oda; §1.5): incremental spring k_r = k_t R*², no dashpot,
// capped at μ_r R* |F_n|. w_rt: rolling part of the relative spin [1/s] (at a
// wall the scaled spin of README F3); M: history torque [N m], updated in
// place when update. Returns the torque on i (−M).
GF_HD GF_DEM_KERNEL Vec3 rolling_epsd2(const Vec3& w_rt, double k_t, double R_eff, double mu_r, double F_n, double dt,
                                bool update, Vec3& M) {
  const double k_r = k_t * R_eff * R_eff;   // §1.5 EPSD2 stiffness [N m]
  // Trial torque, M_old not rescaled. The set-up evaluation (update = false)
  // applies the incremented torque too but does not keep it (LIGGGHTS 3.8,
  // tests/reference/liggghts/README.md F6).
  Vec3 Mt = M + w_rt * (k_r * dt);
  const double M_max = mu_r * R_eff * std::fabs(F_n);
  // Cap without a branch (whether the spring is at its limit changes from
  // step to step in a packing at rest): the factor is exactly 1 below the cap,
  // M_max/|M| above it, and 1 for M = 0 (min(1, inf or NaN) = 1).
  const double s = M_max / std::sqrt(norm2(Mt));
  const double scale = s < 1.0 ? s : 1.0;  // std::min(1.0, s), NaN → 1, written as a select
  Mt *= scale;
  if (update) M = Mt;
  return -Mt;
}

// EPSD (Ai et al. 2011 model C; §1.5): spring k_r = 2.25 k_n μ_r² R*² with
// limit μ_r R* |F_n|, viscous torque C_r ω_rt while below the limit.
// I_r: equivalent rolling inertia [kg m²]; eta_r: damping ratio [-].
GF_HD GF_DEM_KERNEL Vec3 rolling_epsd(const Vec3& w_rt, double k_n, double R_eff, double mu_r, double F_n, double I_r,
                               double eta_r, double dt, bool update, Vec3& M) {
  const double k_r = 2.25 * k_n * mu_r * mu_r * R_eff * R_eff;  // §1.5 EPSD stiffness [N m]
  const Vec3 M_trial = update ? M + w_rt * (k_r * dt) : M;
  const double M_max = mu_r * R_eff * std::fabs(F_n);
  const double M2 = norm2(M_trial);
  // Both branches evaluated, one selected (vectorisable, see tangential_history).
  const bool full = M2 > M_max * M_max;  // full mobilisation: no viscous torque
  // Each sqrt on the side that uses it (a scalar build evaluates one of them).
  const Vec3 M_cap = M_trial * (full ? M_max / std::sqrt(M2) : 1.0);
  const Vec3 damping = w_rt * (full ? 0.0 : eta_r * 2.0 * std::sqrt(I_r * k_r));  // C_r = η_r 2 sqrt(I_r k_r)
  const Vec3 Mt = select(full, M_cap, M_trial);
  if (update) M = Mt;
  const Vec3 zero{};
  return -Mt - select(full, zero, damping);
}

// CDT (Zhou et al. 1999) as LIGGGHTS 3.8 computes it (docs/theory/contact.md §1.7: the
// literature form differs, LIGGGHTS' form is the one implemented): M = μ_r F_el R* ω_rel/|ω_rel| with
// the elastic normal force F_el = k_n δ_n only (no dashpot) and the FULL
// relative spin ω_rel normalised; then the normal part of M is removed
// (unless keep_torsion = 1). Returns the torque on i (−M); 0 for ω_rel = 0.
GF_HD GF_DEM_KERNEL Vec3 rolling_cdt(const Vec3& w_rel, const Vec3& n, double F_el, double R_eff, double mu_r,
                                     double keep_torsion) {
  const double w2 = norm2(w_rel);
  Vec3 M = w_rel * (mu_r * F_el * R_eff / std::sqrt(w2));  // README F4
  M -= ((1.0 - keep_torsion) * dot(M, n)) * n;
  const Vec3 zero{};
  return select(w2 == 0.0, zero, -M);  // selected, not branched (vectorisable)
}

// Flags of ContactOptions as numbers, so that kernels do not branch on them.
struct ContactFlags {
  double damp_t = 1.0;      // 1: tangential damping on, 0: off
  double keep_torsion = 0.0; // 1: rolling uses the full ω_rel, 0: only its tangential part
  bool limit_force = false;
  double eta_r = 0.3;
  static ContactFlags from(const ContactOptions& o) {
    ContactFlags f;
    f.damp_t = o.tangential_damping ? 1.0 : 0.0;
    f.keep_torsion = o.torsion_torque ? 1.0 : 0.0;
    f.limit_force = o.limit_force;
    f.eta_r = o.eta_r;
    return f;
  }
};

// One contact, sphere–sphere or sphere–wall (§1.1, §1.8). n points from j (or
// the wall) to i; delta_n > 0 is the overlap; c_i, c_j the lever arms
// (r − δ_n/2; c_j = 0 and w_j = 0 for a wall); v_rel = v_i − v_j at the
// centres (v_j: wall velocity). Writes the force on i (j gets −F_i) and the
// torques on i and j; returns F_n.
struct ContactResult {
  Vec3 F_i;   // [N]
  Vec3 T_i;   // [N m]
  Vec3 T_j;   // [N m]
  double F_n; // [N]
};

// w_roll: the relative spin fed to the rolling model: ω_i − ω_j for a pair,
// ω_i (r_i − δ_n/2)/(r_i − δ_n) for a wall (LIGGGHTS 3.8, README F3).
template <RollingModel kRoll, CoulombCap kCap>
GF_HD GF_DEM_KERNEL ContactResult contact_kernel_w(const PairMaterial& pm, const ContactFlags& fl, double R_eff,
                                                   double m_eff, double I_r, const Vec3& n, double delta_n, double c_i,
                                                   double c_j, const Vec3& v_rel, const Vec3& w_i, const Vec3& w_j,
                                                   const Vec3& w_roll, double dt, bool update, Vec3& xi, Vec3& M) {
  const double v_n = dot(v_rel, n);                                  // §1.1
  const Vec3 v_t = v_rel - v_n * n;
  const Vec3 v_tc = v_t - cross(c_i * w_i + c_j * w_j, n);           // §1.1 contact-point velocity
  const NormalForce nf = hertz_normal(pm, R_eff, m_eff, delta_n, v_n, fl.damp_t, fl.limit_force);
  const Vec3 F_t = tangential_history<kCap>(v_tc, n, nf.k_t, nf.gamma_t, pm.mu_s, nf.F_n, dt, update, xi);
  const Vec3 nxF = cross(n, F_t);
  ContactResult r;
  r.F_i = nf.F_n * n + F_t;
  r.T_i = -c_i * nxF;                                                // §1.4
  r.T_j = -c_j * nxF;
  r.F_n = nf.F_n;
  if constexpr (kRoll != RollingModel::none) {
    Vec3 T_roll;
    if constexpr (kRoll == RollingModel::cdt) {
      T_roll = rolling_cdt(w_roll, n, nf.k_n * delta_n, R_eff, pm.mu_r, fl.keep_torsion);
    } else {
      const Vec3 w_rt = w_roll - ((1.0 - fl.keep_torsion) * dot(w_roll, n)) * n;  // §1.5
      if constexpr (kRoll == RollingModel::epsd2) {
        T_roll = rolling_epsd2(w_rt, nf.k_t, R_eff, pm.mu_r, nf.F_n, dt, update, M);
      } else {
        T_roll = rolling_epsd(w_rt, nf.k_n, R_eff, pm.mu_r, nf.F_n, I_r, fl.eta_r, dt, update, M);
      }
    }
    r.T_i += T_roll;   // −M on i, +M on j
    r.T_j -= T_roll;
  }
  return r;
}

// A sphere pair: the rolling spin is ω_i − ω_j.
template <RollingModel kRoll, CoulombCap kCap>
GF_HD GF_DEM_KERNEL ContactResult contact_kernel(const PairMaterial& pm, const ContactFlags& fl, double R_eff, double m_eff,
                                          double I_r, const Vec3& n, double delta_n, double c_i, double c_j,
                                          const Vec3& v_rel, const Vec3& w_i, const Vec3& w_j, double dt, bool update,
                                          Vec3& xi, Vec3& M) {
  return contact_kernel_w<kRoll, kCap>(pm, fl, R_eff, m_eff, I_r, n, delta_n, c_i, c_j, v_rel, w_i, w_j, w_i - w_j, dt,
                                       update, xi, M);
}

// Spin fed to the rolling model at a wall (README F3): ω_i (r_i − δ_n/2)/(r_i − δ_n),
// c_i = r_i − δ_n/2 the lever arm, dist = r_i − δ_n the centre–wall distance (> 0).
GF_HD GF_DEM_KERNEL Vec3 wall_rolling_spin(const Vec3& w_i, double c_i, double dist) {
  return dist > 0.0 ? w_i * (c_i / dist) : w_i;
}

}  // namespace gf::dem
