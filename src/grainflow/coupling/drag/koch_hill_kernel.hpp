// Koch & Hill (2001) drag, two of the three forms (docs/theory/drag.md §5.7):
//  * `koch_hill_cfdem`: CFDEMcoupling's KochHillDrag, the reference behaviour of
//    the dissertation's runs: 16.14 in F0, F = F0 + ½ F3 Re for all Re.
//  * `koch_hill_printed`: the dissertation's Eq. 2.24 as printed (17.14, the F1
//    branch below Re_{p,α} = 40) with μ_f in place of the printed ν_f. A TEST-ONLY
//    oracle: it jumps by 16× at Re = 40 and a settling sphere has several
//    equilibria (start from rest: the lowest root). Never a production model.
// Both: K^A_p = 3π μ_f d_p α_f² F (Hill, Koch & Ladd 2001; Benyahia et al. 2006).
// Docs: docs/models/drag/koch_hill_cfdem.md, docs/models/drag/koch_hill_printed.md.
#pragma once

#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling::drag {

inline constexpr double kKochHillSmall = 1e-15;  // φ floor (OpenFOAM SMALL), so φ ln φ → 0 at α_f = 1

// F0(φ), docs/theory/drag.md §5.7 (a)/(b); c17 = 16.14 (CFDEM, van Buijtenen 2011) or 17.14 (as printed, MFiX).
GF_HD inline double koch_hill_F0(double phi, double c17) {
  if (phi > 0.4) return 10.0 * phi / ((1.0 - phi) * (1.0 - phi) * (1.0 - phi));  // dense branch, Eq. 2.24
  const double num = 1.0 + 3.0 * std::sqrt(0.5 * phi) + (135.0 / 64.0) * phi * std::log(phi) + c17 * phi;
  const double den = 1.0 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi;
  return num / den;  // Eq. 2.24 (F0, φ < 0.4)
}
GF_HD inline double koch_hill_F1(double phi) { return 0.110 + 5.10e-4 * std::exp(11.6 * phi); }  // Eq. 2.24
GF_HD inline double koch_hill_F3(double phi) {
  const double q = 1.0 - phi;
  return 0.0673 + 0.212 * phi + 0.0232 / (q * q * q * q * q);  // Eq. 2.24 (F3)
}

struct KochHillCfdem {
  static constexpr const char* name = "koch_hill_cfdem";
  static constexpr double alpha_lo = 0.4;  // CFDEM clamp [0.4, 1], docs/theory/drag.md §5.9
  GF_HD static double alpha(double a) { return clamp_alpha(a, alpha_lo); }  // docs/theory/drag.md §5.9
  GF_HD static double K_A(const DragInput& in) {
    const double a = clamp_alpha(in.alpha_f, alpha_lo);
    const double phi = (1.0 - a) > kKochHillSmall ? 1.0 - a : kKochHillSmall;  // φ = max(SMALL, 1 − α_f), docs/theory/drag.md §5.7 (b)
    const double Re = a * in.rho_f * in.d_p * in.w / in.mu_f;  // diameter-based Re_{p,α}, docs/theory/drag.md §5.7 (b)
    const double F = koch_hill_F0(phi, 16.14) + 0.5 * koch_hill_F3(phi) * Re;  // F = F0 + ½ F3 Re, docs/theory/drag.md §5.7 (b)
    return stokes_K(in.d_p, in.mu_f) * a * a * F;  // K^A_p = 3π μ d α_f² F, docs/theory/drag.md §5.7 (b)
  }
};

struct KochHillPrinted {
  static constexpr const char* name = "koch_hill_printed";
  static constexpr double alpha_lo = 0.4;  // not stated for the printed form; the KH clamp, documented
  GF_HD static double alpha(double a) { return clamp_alpha(a, alpha_lo); }  // docs/theory/drag.md §5.9
  GF_HD static double K_A(const DragInput& in) {
    const double a = clamp_alpha(in.alpha_f, alpha_lo);
    const double phi = (1.0 - a) > kKochHillSmall ? 1.0 - a : kKochHillSmall;
    const double Re = a * in.rho_f * in.d_p * in.w / in.mu_f;  // Re_{p,α}, docs/theory/drag.md §5.7 (a)
    const double F0 = koch_hill_F0(phi, 17.14);                // 17.14 as printed, docs/theory/drag.md §5.7 (a) defect 3
    // Eq. 2.24 as printed: F0 + ¼ F1 Re² for Re < 40, F0 + ½ F3 Re above (docs/theory/drag.md §5.7 (a) defect 4).
    const double F = Re < 40.0 ? F0 + 0.25 * koch_hill_F1(phi) * Re * Re : F0 + 0.5 * koch_hill_F3(phi) * Re;
    // Printed ξ = 18 ν α_f(1−α_f)/d² [..] with μ for ν (defect 1) is the Model-B form (defect 2);
    // times α_f gives the Model-A K^A_p = 3π μ d α_f² F.
    return stokes_K(in.d_p, in.mu_f) * a * a * F;
  }
};

}  // namespace gf::coupling::drag
