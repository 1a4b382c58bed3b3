#include "grainflow/parallel/halo.hpp"

#include <algorithm>
#include <climits>
#include <cstring>
#include <string>
#include <type_traits>

#include "grainflow/core/error.hpp"

namespace gf::parallel {
namespace {

// floor(a / b) for b > 0 and any sign of a.
int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

template <class T>
MPI_Datatype mpi_type() {
  if constexpr (std::is_same_v<T, double>) return MPI_DOUBLE;
  else return MPI_INT64_T;
}

constexpr int kTagFill = 7201;
constexpr int kTagSumBack = 7202;

}  // namespace

// One rectangular piece of the plan: the cells `src` (global indices, inside
// the interior of block src_block) seen as ghost cells src + offset of block
// dst_block. offset is minus the periodic image shift in cells.
struct Transfer {
  int src_block = 0, dst_block = 0;  // global block ids
  int src_local = 0, dst_local = 0;  // index of each block among its owner's local blocks
  grid::IndexBox src;
  std::array<int, 3> offset{0, 0, 0};
  std::int64_t cells() const { return src.volume(); }
};

struct Peer {
  int rank = 0;
  std::vector<Transfer> own_src;  // we own the source (fill: we send; sum_back: we receive)
  std::vector<Transfer> own_dst;  // we own the ghosts (fill: we receive; sum_back: we send)
  std::int64_t own_src_cells = 0, own_dst_cells = 0;
};

struct Halo::Impl {
  MPI_Comm comm = MPI_COMM_SELF;
  int rank = 0;
  int ghost = 0;
  std::vector<grid::IndexBox> boxes;  // this rank's local blocks, in order
  std::vector<Transfer> local;        // both blocks on this rank, plan order
  std::vector<Peer> peers;            // increasing rank

  template <class T>
  void check(const grid::BlockField<T>& f) const {
    bool ok = f.ghost() == ghost && f.num_blocks() == static_cast<int>(boxes.size());
    for (int b = 0; ok && b < f.num_blocks(); ++b) ok = f.box(b) == boxes[b];
    if (!ok)
      throw core::Error("Halo: field layout (" + std::to_string(f.num_blocks()) + " blocks, ghost " +
                        std::to_string(f.ghost()) + ") differs from the plan's (" + std::to_string(boxes.size()) +
                        " blocks, ghost " + std::to_string(ghost) + ")");
  }

  // Visit the rows of a transfer: fn(src_row, dst_row, elements) with
  // pointers into the source interior and the destination ghosts.
  template <class T, class Fn>
  static void rows(const grid::FieldView<T>& sv, const grid::FieldView<T>& dv, const Transfer& t, Fn&& fn) {
    const int nrow = t.src.size(0) * sv.ncomp;
    for (int k = t.src.lo[2]; k < t.src.hi[2]; ++k)
      for (int j = t.src.lo[1]; j < t.src.hi[1]; ++j)
        fn(&sv(t.src.lo[0], j, k), &dv(t.src.lo[0] + t.offset[0], j + t.offset[1], k + t.offset[2]), nrow);
  }
  // Same for one side only (packing and unpacking message buffers).
  template <class T, class Fn>
  static void rows_of(const grid::FieldView<T>& v, const grid::IndexBox& r, const std::array<int, 3>& off,
                      Fn&& fn) {
    const int nrow = r.size(0) * v.ncomp;
    for (int k = r.lo[2]; k < r.hi[2]; ++k)
      for (int j = r.lo[1]; j < r.hi[1]; ++j) fn(&v(r.lo[0] + off[0], j + off[1], k + off[2]), nrow);
  }

  // The two directions of a halo exchange share their messages' layout:
  // forward (fill) sends the owners' interior rows to the ghosts, reverse
  // (sum_back) sends the ghost rows back to the owners. For peer p, the
  // transfers whose data this rank sends are own_src (forward) or own_dst
  // (reverse), those it receives into the others.
  enum class Direction { forward, reverse };

  // Rows of peer p's transfers on this rank's side, in message order:
  // fn(row, elements) on the interior rows of own_src (interiors = true: sent
  // forward, added to in reverse) or on the ghost rows of own_dst (filled
  // forward, sent in reverse).
  template <class T, class Fn>
  static void message_rows(grid::BlockField<T>& f, const Peer& p, bool interiors, Fn&& fn) {
    const std::array<int, 3> zero{0, 0, 0};
    for (const Transfer& t : interiors ? p.own_src : p.own_dst)
      rows_of(f.view(interiors ? t.src_local : t.dst_local), t.src, interiors ? zero : t.offset, fn);
  }

  // Posts the receives and the packed sends of one exchange; the caller
  // waits on the returned requests and unpacks rbuf.
  template <class T>
  std::vector<MPI_Request> post(grid::BlockField<T>& f, Direction dir, std::vector<std::vector<T>>& sbuf,
                                std::vector<std::vector<T>>& rbuf) const {
    const bool fwd = dir == Direction::forward;
    const int nc = f.ncomp();
    const int tag = fwd ? kTagFill : kTagSumBack;
    sbuf.assign(peers.size(), {});
    rbuf.assign(peers.size(), {});
    std::vector<MPI_Request> reqs;
    for (std::size_t p = 0; p < peers.size(); ++p) {
      const std::size_t cells = fwd ? peers[p].own_dst_cells : peers[p].own_src_cells;
      if (cells == 0) continue;
      rbuf[p].resize(cells * nc);
      reqs.emplace_back();
      MPI_Irecv(rbuf[p].data(), count(rbuf[p].size()), mpi_type<T>(), peers[p].rank, tag, comm, &reqs.back());
    }
    for (std::size_t p = 0; p < peers.size(); ++p) {
      const std::size_t cells = fwd ? peers[p].own_src_cells : peers[p].own_dst_cells;
      if (cells == 0) continue;
      sbuf[p].reserve(cells * nc);
      message_rows(f, peers[p], fwd, [&](T* row, int n) { sbuf[p].insert(sbuf[p].end(), row, row + n); });
      reqs.emplace_back();
      MPI_Isend(sbuf[p].data(), count(sbuf[p].size()), mpi_type<T>(), peers[p].rank, tag, comm, &reqs.back());
    }
    return reqs;
  }

  template <class T>
  void do_fill(grid::BlockField<T>& f) const {
    check(f);
    std::vector<std::vector<T>> sbuf, rbuf;
    std::vector<MPI_Request> reqs = post(f, Direction::forward, sbuf, rbuf);
    // Local copies overlap the messages; they read interiors and write
    // ghosts only, so their order does not matter.
    for (const Transfer& t : local)
      rows(f.view(t.src_local), f.view(t.dst_local), t,
           [](T* s, T* d, int n) { std::memcpy(d, s, sizeof(T) * n); });
    MPI_Waitall(static_cast<int>(reqs.size()), reqs.data(), MPI_STATUSES_IGNORE);
    for (std::size_t p = 0; p < peers.size(); ++p) {
      const T* in = rbuf[p].data();
      message_rows(f, peers[p], false, [&](T* row, int n) {
        std::memcpy(row, in, sizeof(T) * n);
        in += n;
      });
    }
  }

  template <class T>
  void do_sum_back(grid::BlockField<T>& f) const {
    check(f);
    std::vector<std::vector<T>> sbuf, rbuf;
    std::vector<MPI_Request> reqs = post(f, Direction::reverse, sbuf, rbuf);
    // Ghost regions are read (above and here) before any is zeroed, and only
    // interiors are added to, so no transfer sees another's result.
    for (const Transfer& t : local)
      rows(f.view(t.src_local), f.view(t.dst_local), t, [](T* owner, T* g, int n) {
        for (int e = 0; e < n; ++e) owner[e] += g[e];
      });
    for (const Transfer& t : local)
      rows_of(f.view(t.dst_local), t.src, t.offset, [](T* row, int n) { std::fill(row, row + n, T{}); });
    for (const Peer& p : peers) message_rows(f, p, false, [](T* row, int n) { std::fill(row, row + n, T{}); });
    MPI_Waitall(static_cast<int>(reqs.size()), reqs.data(), MPI_STATUSES_IGNORE);
    // Unpacked in rank order, so the double version is at least reproducible
    // for a fixed decomposition; int64 sums are exact in any order.
    for (std::size_t p = 0; p < peers.size(); ++p) {
      const T* in = rbuf[p].data();
      message_rows(f, peers[p], true, [&](T* row, int n) {
        for (int e = 0; e < n; ++e) row[e] += in[e];
        in += n;
      });
    }
  }

  static int count(std::size_t n) {
    if (n > static_cast<std::size_t>(INT_MAX)) throw core::Error("Halo: message of " + std::to_string(n) +
                                                                 " elements exceeds the MPI int count");
    return static_cast<int>(n);
  }
};

Halo::Halo(const Decomposition& decomp, const Comm& comm, int ghost) {
  if (ghost < 0) throw core::InputError("halo.ghost", std::to_string(ghost), ">= 0", "cells");
  if (decomp.nranks() != comm.size())
    throw core::Error("Halo: decomposition for " + std::to_string(decomp.nranks()) + " ranks used on a communicator of " +
                      std::to_string(comm.size()));
  auto impl = std::make_shared<Impl>();
  impl->comm = comm.raw();
  impl->rank = comm.rank();
  impl->ghost = ghost;
  impl->boxes = decomp.local_boxes(comm.rank());

  const auto& blocks = decomp.blocks();
  std::vector<int> local_index(blocks.size());
  std::vector<int> next(decomp.nranks(), 0);
  for (const Block& b : blocks) local_index[b.id] = next[b.rank]++;

  const std::array<int, 3> n = decomp.grid().shape();
  const int me = comm.rank();
  std::vector<int> peer_of(decomp.nranks(), -1);
  auto peer = [&](int r) -> Peer& {
    if (peer_of[r] < 0) {
      peer_of[r] = static_cast<int>(impl->peers.size());
      impl->peers.push_back(Peer{r, {}, {}, 0, 0});
    }
    return impl->peers[peer_of[r]];
  };
  // Images s (per axis) with [b.lo + s n, b.hi + s n) meeting [0, n); more
  // than one on each side when the ghost width exceeds the grid.
  auto image_range = [&](const grid::IndexBox& b, int s_lo[3], int s_hi[3]) {
    for (int d = 0; d < 3; ++d) {
      if (decomp.periodic()[d]) {
        s_lo[d] = floor_div(-b.hi[d], n[d]) + 1;
        s_hi[d] = floor_div(n[d] - b.lo[d] - 1, n[d]);
      } else {
        s_lo[d] = s_hi[d] = 0;
      }
    }
  };
  // The ghost blocks that involve this rank: its own blocks, and those whose
  // padded box meets one of ours (equivalently: blocks met by one of ours
  // grown by `ghost`, in some image), so the plan costs O(local neighbours).
  std::vector<char> involved(blocks.size(), 0);
  for (const Block& b : blocks) {
    if (b.rank != me) continue;
    involved[b.id] = 1;
    const grid::IndexBox grown = b.box.grown(ghost);
    int s_lo[3], s_hi[3];
    image_range(grown, s_lo, s_hi);
    for (int sz = s_lo[2]; sz <= s_hi[2]; ++sz)
      for (int sy = s_lo[1]; sy <= s_hi[1]; ++sy)
        for (int sx = s_lo[0]; sx <= s_hi[0]; ++sx)
          for (int id : decomp.blocks_touching(grown.shifted({sx * n[0], sy * n[1], sz * n[2]}))) involved[id] = 1;
  }
  // Every rank enumerates the same global plan in the same order (ghost
  // block id, image shift, owner block id) and keeps its part, so sender and
  // receiver agree on the packing without a handshake.
  for (const Block& dst : blocks) {
    if (!involved[dst.id]) continue;
    const grid::IndexBox padded = dst.box.grown(ghost);
    int s_lo[3], s_hi[3];
    image_range(padded, s_lo, s_hi);
    for (int sz = s_lo[2]; sz <= s_hi[2]; ++sz)
      for (int sy = s_lo[1]; sy <= s_hi[1]; ++sy)
        for (int sx = s_lo[0]; sx <= s_hi[0]; ++sx) {
          const std::array<int, 3> shift{sx * n[0], sy * n[1], sz * n[2]};
          const grid::IndexBox image = padded.shifted(shift);
          for (int sid : decomp.blocks_touching(image)) {
            const Block& src = blocks[sid];
            if (sid == dst.id && sx == 0 && sy == 0 && sz == 0) continue;  // the interior itself
            if (src.rank != me && dst.rank != me) continue;
            Transfer t;
            t.src_block = sid;
            t.dst_block = dst.id;
            t.src_local = local_index[sid];
            t.dst_local = local_index[dst.id];
            t.src = image.intersect(src.box);
            t.offset = {-shift[0], -shift[1], -shift[2]};
            if (src.rank == me && dst.rank == me) {
              impl->local.push_back(t);
            } else if (src.rank == me) {
              Peer& p = peer(dst.rank);
              p.own_src.push_back(t);
              p.own_src_cells += t.cells();
            } else {
              Peer& p = peer(src.rank);
              p.own_dst.push_back(t);
              p.own_dst_cells += t.cells();
            }
          }
        }
  }
  std::sort(impl->peers.begin(), impl->peers.end(), [](const Peer& a, const Peer& b) { return a.rank < b.rank; });
  impl_ = std::move(impl);
}

void Halo::fill(grid::BlockField<double>& f) const { impl_->do_fill(f); }
void Halo::fill(grid::BlockField<std::int64_t>& f) const { impl_->do_fill(f); }
void Halo::sum_back(grid::BlockField<std::int64_t>& f) const { impl_->do_sum_back(f); }
void Halo::sum_back(grid::BlockField<double>& f) const { impl_->do_sum_back(f); }

}  // namespace gf::parallel
