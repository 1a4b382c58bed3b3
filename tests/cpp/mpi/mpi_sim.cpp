// The run layer on 2 ranks: a cell field moved to another block layout
// (load balancing moved the cuts) holds, in every cell of every new block,
// ghosts included, exactly what a consistent old layout held there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "grainflow/parallel/comm.hpp"
#include "grainflow/sim/field_redistribution.hpp"

namespace gf::sim {
namespace {

// A value per (wrapped) cell and component, unique, with a sign so that -0.0 / +0.0 mix-ups would show:
// the cell (0, 0, 0), component 0, holds -0.0.
double code(const parallel::Decomposition& d, std::array<int, 3> c, int n) {
  for (int a = 0; a < 3; ++a) {
    const int m = d.grid().n(a);
    if (d.periodic()[a]) c[a] = ((c[a] % m) + m) % m;
  }
  if (c == std::array<int, 3>{0, 0, 0} && n == 0) return -0.0;
  return (c[0] + 100.0 * c[1] + 1e4 * c[2] + 0.25 * n) * ((c[0] + c[1] + c[2]) % 2 ? -1.0 : 1.0) + 1e-3;
}

struct Layout {
  std::array<bool, 3> periodic;
  std::array<std::vector<int>, 3> from, to;
  int ghost, ncomp;
};

TEST(RedistributeField, EveryCellGetsItsOwnersValue) {
  const parallel::Comm comm;
  const auto g = grid::Grid::uniform({0.0, 0.0, 0.0}, {1.0, 0.6, 1.0}, {8, 6, 10});
  using Cuts = std::array<std::vector<int>, 3>;
  const std::vector<Layout> layouts{
      {{false, false, false}, Cuts{{{}, {}, {5}}}, Cuts{{{}, {}, {3}}}, 1, 1},              // slabs in z, walls
      {{true, false, true}, Cuts{{{4}, {}, {2, 5, 8}}}, Cuts{{{3}, {}, {4, 6, 7}}}, 2, 3},  // mixed, 8 blocks
      {{true, true, true}, Cuts{{{2, 6}, {3}, {}}}, Cuts{{{5, 7}, {1}, {}}}, 2, 2},         // periodic, thin blocks
  };
  for (const Layout& L : layouts) {
    const parallel::Decomposition from(g, L.periodic, L.from, comm.size());
    const parallel::Decomposition to(g, L.periodic, L.to, comm.size());
    grid::BlockField<double> f(from.local_boxes(comm.rank()), L.ghost, L.ncomp, 0.0);
    for (int b = 0; b < f.num_blocks(); ++b) {
      const auto v = f.view(b);
      const auto p = f.padded(f.box(b));
      for (int k = p.lo[2]; k < p.hi[2]; ++k)
        for (int j = p.lo[1]; j < p.hi[1]; ++j)
          for (int i = p.lo[0]; i < p.hi[0]; ++i)
            for (int n = 0; n < L.ncomp; ++n) v(i, j, k, n) = code(from, {i, j, k}, n);
    }
    const grid::BlockField<double> out = redistribute_field(f, from, to, comm);
    ASSERT_EQ(out.num_blocks(), static_cast<int>(to.local_blocks(comm.rank()).size()));
    ASSERT_EQ(out.ghost(), L.ghost);
    ASSERT_EQ(out.ncomp(), L.ncomp);
    int wrong = 0;
    for (int b = 0; b < out.num_blocks(); ++b) {
      EXPECT_EQ(out.box(b), to.local_boxes(comm.rank())[b]);
      const auto v = out.view(b);
      const auto p = out.padded(out.box(b));
      for (int k = p.lo[2]; k < p.hi[2]; ++k)
        for (int j = p.lo[1]; j < p.hi[1]; ++j)
          for (int i = p.lo[0]; i < p.hi[0]; ++i)
            for (int n = 0; n < L.ncomp; ++n) {
              const double want = code(to, {i, j, k}, n), got = v(i, j, k, n);
              if (std::memcmp(&want, &got, sizeof want) != 0) ++wrong;
            }
    }
    EXPECT_EQ(wrong, 0) << "rank " << comm.rank();
    // Both ranks hold blocks before and after (the layouts move blocks between the ranks).
    EXPECT_GT(out.num_blocks(), 0);
  }
}

}  // namespace
}  // namespace gf::sim
