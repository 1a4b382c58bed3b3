// ContactHistory: slot bookkeeping while the lists are rebuilt.
#include "grainflow/dem/contact_history.hpp"

#include <string>

#include "grainflow/core/error.hpp"

namespace gf::dem {

void ContactHistory::reset(int n) {
  count_.assign(n, 0);
  key_.resize(std::size_t(n) * K_);
  xi_.resize(std::size_t(n) * K_);
  M_.resize(std::size_t(n) * K_);
}

void ContactHistory::resize(int n) {
  count_.resize(n, 0);
  key_.resize(std::size_t(n) * K_);
  xi_.resize(std::size_t(n) * K_);
  M_.resize(std::size_t(n) * K_);
}

void ContactHistory::push(int i, std::int64_t key, const core::Vec3& xi, const core::Vec3& M, std::int64_t id_i) {
  const int c = count_[i];
  if (c >= K_)
    throw core::Error("contact history of particle " + std::to_string(id_i) + " needs more than " +
                      std::to_string(K_) + " slots; raise dem.history_slots");
  set(i, c, key, xi, M);
  count_[i] = c + 1;
}

void ContactHistory::remove_if(const std::vector<char>& remove) {
  const int n = size();
  int k = 0;
  for (int i = 0; i < n; ++i) {
    if (remove[i]) continue;
    if (k != i) {
      count_[k] = count_[i];
      for (int c = 0; c < count_[i]; ++c) set(k, c, key(i, c), xi(i, c), M(i, c));
    }
    ++k;
  }
  resize(k);
}

void ContactHistory::permute(const std::vector<int>& order) {
  const int n = static_cast<int>(order.size());
  std::vector<int> cnt(n);
  std::vector<std::int64_t> key(std::size_t(n) * K_);
  std::vector<core::Vec3> xi(std::size_t(n) * K_), M(std::size_t(n) * K_);
  for (int k = 0; k < n; ++k) {
    const int i = order[k];
    cnt[k] = count_[i];
    for (int c = 0; c < cnt[k]; ++c) {
      key[std::size_t(k) * K_ + c] = key_[std::size_t(i) * K_ + c];
      xi[std::size_t(k) * K_ + c] = xi_[std::size_t(i) * K_ + c];
      M[std::size_t(k) * K_ + c] = M_[std::size_t(i) * K_ + c];
    }
  }
  count_.swap(cnt);
  key_.swap(key);
  xi_.swap(xi);
  M_.swap(M);
}

}  // namespace gf::dem
