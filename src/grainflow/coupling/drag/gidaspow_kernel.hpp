// Gidaspow (1994): Ergun for α_f ≤ 0.8, Wen & Yu for α_f > 0.8 (docs/theory/drag.md,
// dissertation Eq. 2.22). `gidaspow` is the literature form (Wen–Yu with
// the c_D = 0.44 cap); `gidaspow_cfdem` is CFDEMcoupling's GidaspowDrag (no cap),
// which the dissertation's Table 5.5 shows was run. The switch is a jump, not a
// blend (at α_f = 0.8, d = 1 mm, Re_{p,α} = 100 Ergun is 1.7× Wen–Yu; docs page).
// Docs: docs/models/drag/gidaspow.md, docs/models/drag/gidaspow_cfdem.md.
#pragma once

#include "grainflow/coupling/drag/ergun_kernel.hpp"
#include "grainflow/coupling/drag/wen_yu_kernel.hpp"

namespace gf::coupling::drag {

inline constexpr double kGidaspowSwitch = 0.8;  // switchingVoidfraction, CFDEM default; docs/theory/drag.md §5.5

GF_HD inline double gidaspow_K_A(const DragInput& in, bool cap) {
  const double a = clamp_alpha(in.alpha_f, 0.1);  // docs/theory/drag.md §5.9: [0.1, 1]
  if (a <= kGidaspowSwitch) return ergun_K_A(in.d_p, in.w, a, in.rho_f, in.mu_f);  // Eq. 2.22, dense branch
  return wen_yu_K_A(in.d_p, in.w, a, in.rho_f, in.mu_f, cap);                      // Eq. 2.22, dilute branch
}

struct Gidaspow {
  static constexpr const char* name = "gidaspow";
  GF_HD static double alpha(double a) { return clamp_alpha(a, 0.1); }  // docs/theory/drag.md §5.9
  GF_HD static double K_A(const DragInput& in) { return gidaspow_K_A(in, true); }
};

struct GidaspowCfdem {
  static constexpr const char* name = "gidaspow_cfdem";
  GF_HD static double alpha(double a) { return clamp_alpha(a, 0.1); }  // docs/theory/drag.md §5.9
  GF_HD static double K_A(const DragInput& in) { return gidaspow_K_A(in, false); }
};

}  // namespace gf::coupling::drag
