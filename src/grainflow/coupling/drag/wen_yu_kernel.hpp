// Wen & Yu (1966) drag: Schiller–Naumann with Re_{p,α} and the hindrance
// factor α_f^{-2.65} in the Model-A β form (docs/theory/drag.md §5.5; the dissertation's
// exponent −2.7 in Eq. 2.22 is an erratum). Capped (c_D = 0.44 above Re_{p,α} = 1000,
// literature form, registry name `wen_yu`) or uncapped (CFDEMcoupling GidaspowDrag).
// Docs: docs/models/drag/wen_yu.md.
#pragma once

#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling::drag {

// K^A_p of Wen–Yu at an already clamped α_f.
GF_HD inline double wen_yu_K_A(double d_p, double w, double alpha, double rho_f, double mu_f, bool cap) {
  const double Re = alpha * rho_f * d_p * w / mu_f;  // Re_{p,α} = α_f d|w|/ν, docs/theory/drag.md §5.5, §5.9
  // c_D Re/24: (1 + 0.15 Re^0.687) for Re ≤ 1000, 0.44 Re/24 above (docs/theory/drag.md §5.5); uncapped: SN at any Re.
  const double cdre24 = (cap && Re > 1000.0) ? 0.44 * Re / 24.0 : 1.0 + 0.15 * std::pow(Re, 0.687);
  // K^A_p = (π/8) c_D ρ_f d_p² |w| α_f^{-1.65} = 3π μ_f d_p (c_D Re_{p,α}/24) α_f^{-2.65}, docs/theory/drag.md §5.5
  // (the extra 1/α_f comes from Re_{p,α} = α_f Re_p in c_D = 24/Re_{p,α}·(…)).
  return stokes_K(d_p, mu_f) * cdre24 * std::pow(alpha, -2.65);
}

struct WenYu {
  static constexpr const char* name = "wen_yu";
  static constexpr double alpha_lo = 0.1;  // docs/theory/drag.md §5.9
  GF_HD static double alpha(double a) { return clamp_alpha(a, alpha_lo); }  // α_f the law uses (docs/theory/drag.md §5.9)
  GF_HD static double K_A(const DragInput& in) {
    return wen_yu_K_A(in.d_p, in.w, clamp_alpha(in.alpha_f, alpha_lo), in.rho_f, in.mu_f, true);
  }
};

}  // namespace gf::coupling::drag
