// gf::grid::for_each_cell — the cell-loop launcher. Every loop over the cells of an IndexBox in cfd/ and
// coupling/ goes through one of the two functions below, so that an OpenMP or GPU backend is added here and
// nowhere else (docs/decisions/0001-gpu-kernel-rules.md; the role of AMReX's ParallelFor). Both visit the
// cells with k outermost and i innermost (x fastest, the storage order of BlockField), on the calling thread.
//
// The loop over a rank's blocks stays at the call site: each block hands its own FieldViews to the kernel,
// and those views are what a device launch would capture.
#pragma once

#include "grainflow/grid/index_box.hpp"

namespace gf::grid {

// for_each_cell(box, f) calls f(i, j, k) once for every cell of the half-open box [lo, hi) (global cell
// indices, negative in ghost layers; no call for an empty box). The contract a parallel backend relies on:
//   * iterations are independent: f(i, j, k) writes only what belongs to its own cell (the cell's values,
//     or a face or ghost value that no other iteration writes) and reads nothing another iteration writes;
//   * f captures FieldViews, raw pointers and locals (rules 1-2 of decision 0001): no allocation, exception
//     or virtual call inside.
// Then the results do not depend on the order of the visits, and running the iterations in parallel
// leaves every value bitwise as the serial k-j-i loop computes it.
template <class F>
inline void for_each_cell(const IndexBox& box, F&& f) {
  for (int k = box.lo[2]; k < box.hi[2]; ++k)
    for (int j = box.lo[1]; j < box.hi[1]; ++j)
      for (int i = box.lo[0]; i < box.hi[0]; ++i) f(i, j, k);
}

// for_each_cell_in_order(box, f): the same visit, guaranteed serial and in k-j-i order under every backend,
// for the loops whose iterations are NOT independent: a sum, maximum or count over cells into a captured
// local (floating-point sums whose last bits depend on the order), a scatter into a per-region table, a
// running buffer index. A backend leaves this one serial; porting such a loop means rewriting it as an
// explicit reduction (decision 0001, rule 5), which can change the last bits of its result.
template <class F>
inline void for_each_cell_in_order(const IndexBox& box, F&& f) {
  for (int k = box.lo[2]; k < box.hi[2]; ++k)
    for (int j = box.lo[1]; j < box.hi[1]; ++j)
      for (int i = box.lo[0]; i < box.hi[0]; ++i) f(i, j, k);
}

}  // namespace gf::grid
