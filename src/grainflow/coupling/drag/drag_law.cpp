#include "grainflow/coupling/drag/drag_law.hpp"

#include <algorithm>

#include "grainflow/core/error.hpp"

namespace gf::coupling::drag {

namespace {
#define GF_DRAG_NAME_(e, S) S::name,
const std::vector<std::string> kDragLawNames = {GF_DRAG_LAWS(GF_DRAG_NAME_)};
#undef GF_DRAG_NAME_

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}
}  // namespace

const std::vector<std::string>& drag_law_names() { return kDragLawNames; }

const std::string& drag_law_name(DragLaw law) { return kDragLawNames.at(static_cast<std::size_t>(law)); }

DragLaw drag_law_from_name(const std::string& name) {
  for (std::size_t k = 0; k < kDragLawNames.size(); ++k)
    if (kDragLawNames[k] == name) return static_cast<DragLaw>(k);
  std::vector<std::string> sorted = kDragLawNames;
  std::sort(sorted.begin(), sorted.end());
  std::string allowed = "one of";
  for (const auto& s : sorted) allowed += " \"" + s + "\"";
  std::string nearest = sorted.front();
  for (const auto& s : sorted)
    if (edit_distance(name, s) < edit_distance(name, nearest)) nearest = s;
  throw core::InputError("coupling.drag", "\"" + name + "\"", allowed, "",
                         "unknown drag law (docs/theory/drag.md §5); did you mean \"" + nearest + "\"?");
}

double drag_law_alpha(DragLaw law, double alpha_f) {
  return with_drag_law(law, [&](auto L) { return decltype(L)::alpha(alpha_f); });
}

double drag_K(DragLaw law, const DragInput& in, bool model_b) {
  return with_drag_law(law, [&](auto L) { return model_K<decltype(L)>(in, model_b); });
}

}  // namespace gf::coupling::drag
