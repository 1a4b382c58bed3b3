// gf::parallel particle ghosts and migration, independent of how a particle
// is stored: callers give positions and get back who must receive which
// particle (with the periodic shift to add), then pack bytes themselves and
// send them with Comm::exchange (pack_raw / unpack_raw below write and read
// the records).
#pragma once

#include <cstring>
#include <type_traits>
#include <vector>

#include "grainflow/core/vec3.hpp"
#include "grainflow/parallel/decomposition.hpp"

namespace gf::parallel {

struct GhostSend {
  int index;        // local particle index
  int rank;         // destination rank (may be our own rank for a periodic image)
  core::Vec3 shift; // add to the position of the copy [m]
};

// Every (rank, periodic image) that needs a ghost copy of particle i: those
// whose owned region, grown by `halo` [m], holds x_i + shift. The real
// particle itself (own rank, zero shift) is not listed. Sorted by (index,
// rank, shift) so that the order is deterministic.
// "Grown by halo" is per block and closed: x + shift lies in
// [Block::lo - halo, Block::hi + halo] on every axis (a copy exactly `halo`
// away is sent). shift = k * L per periodic axis for every integer k that
// qualifies (no minimum-image shortcut: near a corner one particle may go to
// several images of the same rank, and with halo >= L to more than one image
// per side). Cost per particle: a binary search per axis and image, then the
// touched blocks only (independent of the total number of blocks).
std::vector<GhostSend> select_ghosts(const Decomposition& decomp, int my_rank, const core::Vec3* x, int n,
                                     double halo);

// Destination rank of each particle after it moved (after wrapping); -1 for a
// particle that left through a non-periodic side. The caller wraps the stored
// position with Decomposition::wrap before packing it for the new owner.
std::vector<int> migration_targets(const Decomposition& decomp, const core::Vec3* x, int n);

// Appends the bytes of v to a message buffer / reads a value back and advances
// p. Both ends run the same build, so the bytes need no conversion.
template <class T>
void pack_raw(std::vector<char>& b, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const char* p = reinterpret_cast<const char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T>
T unpack_raw(const char*& p) {
  static_assert(std::is_trivially_copyable_v<T>);
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

}  // namespace gf::parallel
