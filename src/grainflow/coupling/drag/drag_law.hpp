// gf::coupling::drag registry: the drag law chosen by name in [coupling] drag,
// mapped once to an enum, then to the law's kernel struct by with_drag_law()
// outside the particle loop (STYLE.md §3.3: no dispatch per particle).
// Every law returns K^A_p [kg/s] (Model A, F_D = K^A_p (u − v_p)); Model B uses
// K^B_p = K^A_p/α_f with the law's clamped α_f (docs/theory/drag.md §5.1).
// How to add a law, in three steps:
//   1. write coupling/drag/<name>_kernel.hpp with a struct holding `name`, GF_HD `K_A(const DragInput&)` and
//      GF_HD `alpha(double)` (the α_f the law uses after its clamp), and include it below;
//   2. add one row X(<enum_name>, <KernelStruct>) to GF_DRAG_LAWS below (the enum, the name list and the
//      dispatch are generated from it; the case schema takes the names from the engine);
//   3. add docs/models/drag/<name>.md (a ctest fails for a registered law without its page).
#pragma once

#include <string>
#include <vector>

#include "grainflow/coupling/drag/beetstra_kernel.hpp"
#include "grainflow/coupling/drag/di_felice_kernel.hpp"
#include "grainflow/coupling/drag/ergun_kernel.hpp"
#include "grainflow/coupling/drag/gidaspow_kernel.hpp"
#include "grainflow/coupling/drag/koch_hill_kernel.hpp"
#include "grainflow/coupling/drag/schiller_naumann_kernel.hpp"
#include "grainflow/coupling/drag/wen_yu_kernel.hpp"

namespace gf::coupling::drag {

// The registry: one row per law, (enum value, kernel struct). The row order is the enum order and the order
// of drag_law_names().
#define GF_DRAG_LAWS(X)                 \
  X(schiller_naumann, SchillerNaumann) \
  X(di_felice, DiFelice)               \
  X(gidaspow, Gidaspow)                \
  X(gidaspow_cfdem, GidaspowCfdem)     \
  X(koch_hill_cfdem, KochHillCfdem)    \
  X(koch_hill_printed, KochHillPrinted) \
  X(ergun, Ergun)                      \
  X(wen_yu, WenYu)                     \
  X(beetstra, Beetstra)

#define GF_DRAG_ENUM_(e, S) e,
enum class DragLaw { GF_DRAG_LAWS(GF_DRAG_ENUM_) };
#undef GF_DRAG_ENUM_

// Registered names, in enum order.
const std::vector<std::string>& drag_law_names();
// Name of a law (the case-file value).
const std::string& drag_law_name(DragLaw law);
// Parse a case value; an unknown name throws core::InputError("coupling.drag", ...) listing the valid names
// (sorted) and the nearest match.
DragLaw drag_law_from_name(const std::string& name);

// Call f(Law{}) with the kernel struct of `law`: the one switch, hoisted outside the loop.
template <class F>
decltype(auto) with_drag_law(DragLaw law, F&& f) {
#define GF_DRAG_CASE_(e, S) \
  case DragLaw::e:          \
    return f(S{});
  switch (law) { GF_DRAG_LAWS(GF_DRAG_CASE_) }
#undef GF_DRAG_CASE_
  return f(SchillerNaumann{});  // unreachable: every enum value is handled above
}

// K_p of law L in the model convention: K^A, or K^B = K^A/α_f with the law's α_f (docs/theory/drag.md §5.1); α_f ≤ 1
// is guarded for Schiller–Naumann, which has no clamp.
template <class L>
GF_HD inline double model_K(const DragInput& in, bool model_b) {
  const double K = L::K_A(in);
  if (!model_b) return K;
  const double a = L::alpha(in.alpha_f);
  return K / (a < 1.0 ? a : 1.0);
}

// The α_f a law actually uses (its clamp, docs/theory/drag.md §5.9); Schiller–Naumann ignores α_f (returns the input).
double drag_law_alpha(DragLaw law, double alpha_f);

// One particle outside any loop (tests, Python, reports): K_p [kg/s] for Model A, or Model B (K^A/α_f, α_f clamped).
double drag_K(DragLaw law, const DragInput& in, bool model_b = false);

}  // namespace gf::coupling::drag
