// gf::sim::redistribute_field (see field_redistribution.hpp).
#include "grainflow/sim/field_redistribution.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "grainflow/core/error.hpp"

namespace gf::sim {
namespace {

struct Source {
  std::array<int, 3> cell;  // where the old owner holds the value (wrapped, maybe a boundary ghost)
  int block;                // old owner block id
};

Source source_of(const parallel::Decomposition& from, std::array<int, 3> c) {
  const grid::Grid& g = from.grid();
  std::array<int, 3> clamped{};
  for (int d = 0; d < 3; ++d) {
    const int n = g.n(d);
    if (from.periodic()[d]) c[d] = ((c[d] % n) + n) % n;
    clamped[d] = std::clamp(c[d], 0, n - 1);
  }
  return {c, from.block_of_cell(clamped[0], clamped[1], clamped[2])};
}

// Calls visit(cell) for every cell of every padded box of rank r's blocks in `to`, in a fixed order.
template <class F>
void for_padded_cells(const parallel::Decomposition& to, int r, int ghost, F&& visit) {
  for (const grid::IndexBox& b : to.local_boxes(r)) {
    const grid::IndexBox p = b.grown(ghost);
    for (int k = p.lo[2]; k < p.hi[2]; ++k)
      for (int j = p.lo[1]; j < p.hi[1]; ++j)
        for (int i = p.lo[0]; i < p.hi[0]; ++i) visit(std::array<int, 3>{i, j, k});
  }
}

}  // namespace

grid::BlockField<double> redistribute_field(const grid::BlockField<double>& f, const parallel::Decomposition& from,
                                            const parallel::Decomposition& to, const parallel::Comm& comm) {
  const int me = comm.rank(), nranks = comm.size();
  const int ghost = f.ghost(), nc = f.ncomp();
  std::vector<int> local_of(from.blocks().size(), -1);  // old block id -> index in f
  {
    const auto lb = from.local_blocks(me);
    if (static_cast<int>(lb.size()) != f.num_blocks())
      throw core::Error("redistribute_field: the field does not live on this rank's blocks of the old layout");
    for (std::size_t k = 0; k < lb.size(); ++k) local_of[lb[k]] = static_cast<int>(k);
  }
  const std::size_t row = sizeof(double) * static_cast<std::size_t>(nc);
  // Send to each rank, in the order it walks its new padded cells, the values this rank owns.
  std::vector<std::vector<char>> send(nranks);
  for (int r = 0; r < nranks; ++r)
    for_padded_cells(to, r, ghost, [&](const std::array<int, 3>& c) {
      const Source s = source_of(from, c);
      if (s.block < 0 || from.blocks()[s.block].rank != me) return;
      const auto v = f.view(local_of[s.block]);
      const double* src = &v(s.cell[0], s.cell[1], s.cell[2], 0);
      auto& buf = send[r];
      const std::size_t at = buf.size();
      buf.resize(at + row);
      std::memcpy(buf.data() + at, src, row);
    });
  const std::vector<std::vector<char>> recv = comm.exchange(send);
  grid::BlockField<double> out(to.local_boxes(me), ghost, nc, 0.0);
  std::vector<std::size_t> pos(nranks, 0);
  int b = -1;
  for (const grid::IndexBox& box : to.local_boxes(me)) {
    ++b;
    const auto v = out.view(b);
    const grid::IndexBox p = box.grown(ghost);
    for (int k = p.lo[2]; k < p.hi[2]; ++k)
      for (int j = p.lo[1]; j < p.hi[1]; ++j)
        for (int i = p.lo[0]; i < p.hi[0]; ++i) {
          const Source s = source_of(from, {i, j, k});
          if (s.block < 0) continue;  // cannot happen on a grid of >= 1 cell per axis; left at 0
          const int o = from.blocks()[s.block].rank;
          if (pos[o] + row > recv[o].size()) throw core::Error("redistribute_field: short message from a rank");
          std::memcpy(&v(i, j, k, 0), recv[o].data() + pos[o], row);
          pos[o] += row;
        }
  }
  for (int r = 0; r < nranks; ++r)
    if (pos[r] != recv[r].size()) throw core::Error("redistribute_field: long message from a rank");
  return out;
}

}  // namespace gf::sim
