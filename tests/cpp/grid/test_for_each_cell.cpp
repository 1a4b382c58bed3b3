// The cell-loop launchers: every cell of a box visited exactly once, k outermost and i innermost (the
// storage order of a BlockField, which today's bitwise results depend on), nothing for empty boxes, and
// boxes anywhere in index space (ghost layers, negative indices).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "grainflow/grid/block_field.hpp"
#include "grainflow/grid/for_each_cell.hpp"

namespace gf::grid {
namespace {

using Cell = std::array<int, 3>;

// The visits of one launcher, in the order they came.
template <class Launch>
std::vector<Cell> visits(const IndexBox& box, Launch launch) {
  std::vector<Cell> v;
  launch(box, [&](int i, int j, int k) { v.push_back({i, j, k}); });
  return v;
}

const auto kForEachCell = [](const IndexBox& b, auto&& f) { for_each_cell(b, f); };
const auto kInOrder = [](const IndexBox& b, auto&& f) { for_each_cell_in_order(b, f); };

// Expected sequence, written out independently of the launcher: the n-th visit is cell
// (lo0 + n % nx, lo1 + (n / nx) % ny, lo2 + n / (nx ny)).
std::vector<Cell> expected_kji(const IndexBox& b) {
  std::vector<Cell> e;
  const std::int64_t nx = b.size(0), ny = b.size(1);
  for (std::int64_t n = 0; n < b.volume(); ++n)
    e.push_back({b.lo[0] + int(n % nx), b.lo[1] + int((n / nx) % ny), b.lo[2] + int(n / (nx * ny))});
  return e;
}

template <class Launch>
void check_every_cell_once_in_kji_order(const IndexBox& box, Launch launch) {
  const auto v = visits(box, launch);
  ASSERT_EQ(static_cast<std::int64_t>(v.size()), box.volume());
  EXPECT_EQ(v, expected_kji(box));
  // Exactly once: a count per cell of the box, every count 1.
  std::vector<int> count(static_cast<std::size_t>(box.volume()), 0);
  for (const Cell& c : v) {
    ASSERT_TRUE(box.contains(c[0], c[1], c[2])) << c[0] << " " << c[1] << " " << c[2];
    const std::int64_t n = (c[0] - box.lo[0]) + std::int64_t(box.size(0)) * ((c[1] - box.lo[1]) +
                                                                             std::int64_t(box.size(1)) * (c[2] - box.lo[2]));
    ++count[static_cast<std::size_t>(n)];
  }
  for (int c : count) EXPECT_EQ(c, 1);
}

TEST(ForEachCell, VisitsEveryCellOnceInKjiOrder) {
  const IndexBox box{{0, 0, 0}, {4, 3, 5}};
  check_every_cell_once_in_kji_order(box, kForEachCell);
  check_every_cell_once_in_kji_order(box, kInOrder);
  const auto v = visits(box, kForEachCell);
  EXPECT_EQ(v.front(), (Cell{0, 0, 0}));
  EXPECT_EQ(v[1], (Cell{1, 0, 0}));  // i innermost
  EXPECT_EQ(v[4], (Cell{0, 1, 0}));  // then j
  EXPECT_EQ(v[12], (Cell{0, 0, 1}));  // k outermost
  EXPECT_EQ(v.back(), (Cell{3, 2, 4}));
}

TEST(ForEachCell, OffsetBoxesIncludingNegativeIndices) {
  // A rank's block away from the origin, the same block with its ghost layer (negative indices), a
  // one-cell-thick ghost plane, a single cell.
  const IndexBox block{{3, 7, 2}, {6, 9, 6}};
  for (const IndexBox& b : {block, block.grown(1), IndexBox{{-1, -1, -4}, {5, 0, 3}}, IndexBox{{-2, 5, 9}, {-1, 6, 10}}}) {
    check_every_cell_once_in_kji_order(b, kForEachCell);
    check_every_cell_once_in_kji_order(b, kInOrder);
  }
  const auto v = visits(IndexBox{{-2, 5, 9}, {-1, 6, 10}}, kForEachCell);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], (Cell{-2, 5, 9}));
}

TEST(ForEachCell, EmptyBoxesVisitNothing) {
  // Zero extent along any one axis, and inverted boxes (hi < lo), which IndexBox::intersect produces for
  // disjoint boxes.
  const IndexBox a{{0, 0, 0}, {4, 4, 4}};
  const std::vector<IndexBox> empty = {IndexBox{},
                                       {{0, 0, 0}, {0, 4, 4}},
                                       {{0, 0, 0}, {4, 0, 4}},
                                       {{0, 0, 0}, {4, 4, 0}},
                                       {{2, 2, 2}, {1, 5, 5}},
                                       {{-3, 0, 0}, {-5, 2, 2}},
                                       a.intersect(a.shifted({10, 0, 0}))};
  for (const IndexBox& b : empty) {
    ASSERT_TRUE(b.empty());
    EXPECT_TRUE(visits(b, kForEachCell).empty());
    EXPECT_TRUE(visits(b, kInOrder).empty());
  }
}

TEST(ForEachCell, OrderIsTheStorageOrderOfABlockField) {
  // Over the padded box of a BlockField, consecutive visits step through its storage one cell (ncomp
  // elements) at a time from the first element to the last: the loops of the solvers walk memory in order.
  const IndexBox box{{2, -1, 4}, {5, 3, 6}};
  BlockField<double> f({box}, 1, 2, 0.0);
  const FieldView<double> v = f.view(0);
  const double* base = f.storage(0).data();
  std::int64_t next = 0;
  for_each_cell(f.padded(box), [&](int i, int j, int k) {
    EXPECT_EQ(&v(i, j, k, 0) - base, next);
    next += f.ncomp();
  });
  EXPECT_EQ(next, static_cast<std::int64_t>(f.storage(0).size()));
}

TEST(ForEachCell, KernelWritesOnlyItsOwnCell) {
  // The contract's pattern: a kernel capturing views writes its own cell from its neighbours; over the
  // interior of a block with one ghost layer, every interior value is set once and no ghost is touched.
  const IndexBox box{{-2, 0, 1}, {2, 3, 4}};
  BlockField<double> in({box}, 1, 1, 0.0), out({box}, 1, 1, -1.0);
  const FieldView<double> a = in.view(0);
  for_each_cell(in.padded(box), [=](int i, int j, int k) { a(i, j, k) = 100.0 * i + 10.0 * j + k; });
  const FieldView<const double> ac = in.view(0);
  const FieldView<double> o = out.view(0);
  for_each_cell(box, [=](int i, int j, int k) { o(i, j, k) = ac(i + 1, j, k) - ac(i - 1, j, k); });
  for_each_cell_in_order(out.padded(box), [&](int i, int j, int k) {
    EXPECT_EQ(o(i, j, k), box.contains(i, j, k) ? 200.0 : -1.0) << i << " " << j << " " << k;
  });
}

}  // namespace
}  // namespace gf::grid
