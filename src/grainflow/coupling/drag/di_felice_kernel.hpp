// Di Felice (1994) drag: DallaValle's single-sphere c_D on the superficial slip,
// hindered by α_f^{-χ} (docs/theory/drag.md §5.6, dissertation Eq. 2.23 which prints the
// Model-B exponent 1 − χ). Model A: K^A_p = (π/8) c_D ρ_f d_p² |w| α_f^{2−χ}.
// Docs: docs/models/drag/di_felice.md.
#pragma once

#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling::drag {

struct DiFelice {
  static constexpr const char* name = "di_felice";
  static constexpr double alpha_lo = 0.3;  // CFDEM DiFeliceDrag clamp [0.3, 1], docs/theory/drag.md §5.9
  GF_HD static double alpha(double a) { return clamp_alpha(a, alpha_lo); }  // α_f the law uses (docs/theory/drag.md §5.9)
  GF_HD static double K_A(const DragInput& in) {
    const double a = clamp_alpha(in.alpha_f, alpha_lo);
    const double Re = a * in.rho_f * in.d_p * in.w / in.mu_f;  // Re_{p,α}, docs/theory/drag.md §5.6
    const double lgRe = std::log10(Re > 1e-300 ? Re : 1e-300);  // Re → 0: χ → 3.7 (the exp term vanishes)
    const double chi = 3.7 - 0.65 * std::exp(-0.5 * (1.5 - lgRe) * (1.5 - lgRe));  // Eq. 2.23, docs/theory/drag.md §5.6
    // c_D |w| with c_D = (0.63 + 4.8/√Re_{p,α})² (DallaValle 1948), written as
    // (0.63 √|w| + 4.8 √(μ/(α ρ d)))² so that |w| → 0 stays finite (docs/theory/drag.md §5.1).
    const double s = 0.63 * std::sqrt(in.w) + 4.8 * std::sqrt(in.mu_f / (a * in.rho_f * in.d_p));
    // K^A_p = (π/8) c_D ρ_f d_p² |w| α_f^{2−χ}, docs/theory/drag.md §5.6 (Model A)
    return kPi / 8.0 * s * s * in.rho_f * in.d_p * in.d_p * std::pow(a, 2.0 - chi);
  }
};

}  // namespace gf::coupling::drag
