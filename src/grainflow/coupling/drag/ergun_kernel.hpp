// Ergun (1952) packed-bed drag in the Model-A β form of Gidaspow (1994) and
// Zhu et al. (2007) (docs/theory/drag.md §5.4, dissertation Eq. 2.21 corrected from
// its Model-B print). Valid for dense beds; no viscous term as α_f → 1.
// Docs: docs/models/drag/ergun.md.
#pragma once

#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling::drag {

// K^A_p of Ergun at an already clamped α_f.
GF_HD inline double ergun_K_A(double d_p, double w, double alpha, double rho_f, double mu_f) {
  const double alpha_p = 1.0 - alpha;
  const double V_p = kPi * d_p * d_p * d_p / 6.0;
  // K^A_p = V_p [150 α_p μ_f/(α_f d_p²) + 1.75 ρ_f |w|/d_p], docs/theory/drag.md §5.4 (from β_A = 150 α_p² μ/(α_f d²) + 1.75 α_p ρ|w|/d).
  return V_p * (150.0 * alpha_p * mu_f / (alpha * d_p * d_p) + 1.75 * rho_f * w / d_p);
}

struct Ergun {
  static constexpr const char* name = "ergun";
  static constexpr double alpha_lo = 0.1;  // interpolated α_f clamp [0.1, 1], docs/theory/drag.md §5.9
  GF_HD static double alpha(double a) { return clamp_alpha(a, alpha_lo); }  // α_f the law uses (docs/theory/drag.md §5.9)
  GF_HD static double K_A(const DragInput& in) {
    return ergun_K_A(in.d_p, in.w, clamp_alpha(in.alpha_f, alpha_lo), in.rho_f, in.mu_f);
  }
};

}  // namespace gf::coupling::drag
