// Internal helpers shared by the VansSolver translation units (vans_solver.cpp,
// vans_step.cpp, vans_fields.cpp): index arithmetic on cell triples and the
// face-kind codes of the static face tables; cell loops go through
// grid::for_each_cell. Not a public API.
#pragma once

#include <array>

#include "grainflow/grid/block_field.hpp"
#include "grainflow/grid/for_each_cell.hpp"

namespace gf::cfd::detail {

using Idx = std::array<int, 3>;
using View = grid::FieldView<double>;
using CView = grid::FieldView<const double>;

// Face kinds of the static face tables.
constexpr int kKindUnknown = 0;  // interior face: solved by the momentum equation
constexpr int kKindFixed = 1;    // wall or inlet face: velocity prescribed
constexpr int kKindOutlet = 2;   // pressure-boundary face: zero-gradient predictor, corrected by the projection

// q with q[d] += s.
inline Idx sh(Idx q, int d, int s) {
  q[d] += s;
  return q;
}
template <class V>
inline auto& at(const V& v, const Idx& q, int c = 0) {
  return v(q[0], q[1], q[2], c);
}
inline CView cv(const grid::BlockField<double>& f, int b) { return f.view(b); }

}  // namespace gf::cfd::detail
