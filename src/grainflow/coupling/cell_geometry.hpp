// gf::coupling::CellGeometry — cell lookups shared by deposition and
// interpolation: unwrapped cell indices of a coordinate (periodic images one
// period either side), extended cell centres (periodic or mirror images) and
// the mirror fold at non-periodic sides. Rule for ties: a point on a face
// belongs to the cell above it (grid::Grid::locate; docs/theory/void_fraction.md §4.3).
#pragma once

#include <array>

#include "grainflow/parallel/decomposition.hpp"

namespace gf::coupling {

class CellGeometry {
 public:
  CellGeometry() = default;
  explicit CellGeometry(const parallel::Decomposition& dc) : grid_(dc.grid()), periodic_(dc.periodic()) {}

  const grid::Grid& grid() const { return grid_; }
  bool periodic(int d) const { return periodic_[d]; }

  // Unwrapped cell index of x along d; -1 or n outside a non-periodic side.
  int cell(int d, double x) const {
    const int n = grid_.n(d);
    const double lo = grid_.lo()[d], hi = grid_.hi()[d], L = hi - lo;
    if (x >= lo && x < hi) return grid_.locate(d, x);
    if (!periodic_[d]) return x < lo ? -1 : n;
    if (x < lo) return grid_.locate(d, x + L) - n;
    return grid_.locate(d, x - L) + n;
  }
  // Centre of an unwrapped cell [m]: periodic image, or mirror image about the wall face.
  double centre(int d, int i) const {
    const int n = grid_.n(d);
    if (i >= 0 && i < n) return grid_.centre(d, i);
    const double lo = grid_.lo()[d], hi = grid_.hi()[d], L = hi - lo;
    if (periodic_[d]) {
      const int q = (i >= 0 ? i / n : -((-i + n - 1) / n));
      return grid_.centre(d, i - q * n) + q * L;
    }
    return i < 0 ? 2.0 * lo - grid_.centre(d, -1 - i) : 2.0 * hi - grid_.centre(d, 2 * n - 1 - i);
  }
  // Mirror an index outside a non-periodic side back inside (periodic axes unchanged).
  int fold(int d, int i) const {
    if (periodic_[d]) return i;
    const int n = grid_.n(d);
    while (i < 0 || i >= n) i = i < 0 ? -1 - i : 2 * n - 1 - i;
    return i;
  }
  // Wrapped index in [0, n) (for cell widths and volumes).
  int wrapped(int d, int i) const {
    const int n = grid_.n(d);
    return ((i % n) + n) % n;
  }
  // Lower of the two cell centres around x along d and the fraction t ∈ [0, 1) towards the upper one
  // (cloud-in-cell), both before the fold.
  void bracket(int d, double x, int& i0, double& t) const {
    i0 = cell(d, x);
    if (x < centre(d, i0)) --i0;
    const double c0 = centre(d, i0), c1 = centre(d, i0 + 1);
    t = (x - c0) / (c1 - c0);
  }

 private:
  grid::Grid grid_;
  std::array<bool, 3> periodic_{false, false, false};
};

}  // namespace gf::coupling
