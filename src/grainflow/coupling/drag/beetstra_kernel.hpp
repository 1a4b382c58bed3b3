// Beetstra, van der Hoef & Kuipers (2007) drag from lattice-Boltzmann data
// (docs/theory/drag.md §5.8, grainflow extension), AIChE J. 53(2):489–501, Eq. (24).
// K^A_p = 3π μ_f d_p α_f F: Beetstra's F normalises the drag by 3πμ d U_superficial.
// Docs: docs/models/drag/beetstra.md.
#pragma once

#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling::drag {

struct Beetstra {
  static constexpr const char* name = "beetstra";
  static constexpr double alpha_lo = 0.4;  // not stated in the paper; docs/theory/drag.md §5.9 chooses [0.4, 1]
  GF_HD static double alpha(double a) { return clamp_alpha(a, alpha_lo); }  // α_f the law uses (docs/theory/drag.md §5.9)
  GF_HD static double K_A(const DragInput& in) {
    const double a = clamp_alpha(in.alpha_f, alpha_lo);
    const double phi = 1.0 - a;
    const double Re = a * in.rho_f * in.d_p * in.w / in.mu_f;  // Re = α_f ρ d|w|/μ, docs/theory/drag.md §5.8
    // Third term [0.413 Re/(24 α²)]·[1/α + 3φα + 8.4 Re^−0.343]/[1 + 10^{3φ} Re^{−(1+4φ)/2}] with numerator
    // and denominator multiplied by Re^{(1+4φ)/2}, so that Re → 0 gives 0 instead of 0·∞ (docs/theory/drag.md §5.1).
    const double e = 0.5 * (1.0 + 4.0 * phi);
    const double Re_e = std::pow(Re, e);
    const double num = (Re / a + 3.0 * phi * a * Re + 8.4 * std::pow(Re, 0.657)) * Re_e;
    const double den = Re_e + std::pow(10.0, 3.0 * phi);
    const double F = 10.0 * phi / (a * a) + a * a * (1.0 + 1.5 * std::sqrt(phi))  // docs/theory/drag.md §5.8, first two terms
                     + 0.413 / (24.0 * a * a) * num / den;                          // docs/theory/drag.md §5.8, inertial term
    return stokes_K(in.d_p, in.mu_f) * a * F;  // K^A_p = 3π μ d α_f F, docs/theory/drag.md §5.8
  }
};

}  // namespace gf::coupling::drag
