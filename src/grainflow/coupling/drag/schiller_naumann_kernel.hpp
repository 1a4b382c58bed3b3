// Schiller & Naumann (1933) single-sphere drag with CFDEMcoupling's Newton cap
// c_D = max(0.44, SN), Re_p without α_f (docs/theory/drag.md §5.2, dissertation Eq. 2.5).
// No void-fraction dependence: the law is for an isolated sphere.
// Docs: docs/models/drag/schiller_naumann.md.
#pragma once

#include "grainflow/coupling/drag/drag_input.hpp"

namespace gf::coupling::drag {

// Re·c_D/24 of Schiller–Naumann with the 0.44 cap, written so that Re → 0 is finite
// (docs/theory/drag.md §5.1: "evaluate c_D·Re analytically").
GF_HD inline double schiller_naumann_cdre24(double Re) {
  const double sn = 1.0 + 0.15 * std::pow(Re, 0.687);  // Eq. 2.5, Schiller & Naumann 1933; docs/theory/drag.md §5.2
  const double cap = 0.44 * Re / 24.0;                 // c_D = 0.44 Newton cap, CFDEM SchillerNaumannDrag; docs/theory/drag.md §5.2
  return sn > cap ? sn : cap;
}

struct SchillerNaumann {
  static constexpr const char* name = "schiller_naumann";
  GF_HD static double alpha(double a) { return a; }  // no α_f dependence, no clamp (docs/theory/drag.md §5.9)
  GF_HD static double K_A(const DragInput& in) {
    const double Re = in.rho_f * in.d_p * in.w / in.mu_f;  // Re_p = d|w|/ν, no α_f (docs/theory/drag.md §5.9)
    // K_p = (π/8) c_D ρ_f d_p² |w| = 3π μ_f d_p (c_D Re/24), docs/theory/drag.md §5.2 Eq. 2.4.
    return stokes_K(in.d_p, in.mu_f) * schiller_naumann_cdre24(Re);
  }
};

}  // namespace gf::coupling::drag
