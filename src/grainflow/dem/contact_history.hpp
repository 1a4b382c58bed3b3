// gf::dem::ContactHistory — the tangential (ξ) and rolling (M) histories of
// the contacts while the neighbour lists are rebuilt. Between rebuilds they
// live in the list pairs; at a rebuild they are parked here, in a fixed number
// of slots per owned particle keyed by the partner's global id (walls:
// −1 − wall id), follow the particle through removal, sorting and migration,
// and are read back by the new lists (docs/models/contact/hertz.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "grainflow/core/vec3.hpp"

namespace gf::dem {

class ContactHistory {
 public:
  // Slots per particle (dem.history_slots, ≥ 1).
  explicit ContactHistory(int slots_per_particle) : K_(slots_per_particle) {}

  int slots_per_particle() const { return K_; }
  // Particles holding slots; 0 outside a rebuild (the slots are then unused).
  int size() const { return static_cast<int>(count_.size()); }
  void clear() { count_.clear(); }
  // n particles, all slots empty.
  void reset(int n);
  // n particles: the first min(n, size()) keep their slots, new ones start empty.
  void resize(int n);

  // Adds a history of particle i with the partner `key`; throws core::Error
  // naming the particle (global id `id_i`) when its slots are full.
  void push(int i, std::int64_t key, const core::Vec3& xi, const core::Vec3& M, std::int64_t id_i);
  // The history of particle i with the partner `key`, zero when there is none.
  void find(int i, std::int64_t key, core::Vec3& xi, core::Vec3& M) const {
    const std::size_t base = std::size_t(i) * K_;
    for (int c = 0; c < count_[i]; ++c)
      if (key_[base + c] == key) {
        xi = xi_[base + c];
        M = M_[base + c];
        return;
      }
    xi = {};
    M = {};
  }

  // Follow the particle store: drop particles where remove[i] (keeping the
  // order of the rest), or reorder (new entry k is old entry order[k]).
  void remove_if(const std::vector<char>& remove);
  void permute(const std::vector<int>& order);

  // Slot access (migration packs and unpacks them).
  int count(int i) const { return count_[i]; }
  void set_count(int i, int c) { count_[i] = c; }
  std::int64_t key(int i, int c) const { return key_[std::size_t(i) * K_ + c]; }
  const core::Vec3& xi(int i, int c) const { return xi_[std::size_t(i) * K_ + c]; }
  const core::Vec3& M(int i, int c) const { return M_[std::size_t(i) * K_ + c]; }
  void set(int i, int c, std::int64_t key, const core::Vec3& xi, const core::Vec3& M) {
    const std::size_t s = std::size_t(i) * K_ + c;
    key_[s] = key;
    xi_[s] = xi;
    M_[s] = M;
  }

 private:
  int K_;
  std::vector<int> count_;          // filled slots per particle
  std::vector<std::int64_t> key_;   // partner key per slot, size() × K_
  std::vector<core::Vec3> xi_, M_;  // tangential history [m], rolling history [N m] per slot
};

}  // namespace gf::dem
