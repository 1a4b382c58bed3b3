// gf::dem::CellGrid — uniform binning cells over a box for the neighbour
// search, the cell sort of the particles and the triangle bins of mesh walls.
// Cells are at least `cut` wide and at most about `max_cells` in all (the cell
// width grows by 1.26 until they fit), so a box much larger than the particles
// cannot exhaust memory. Points outside the box fall into the edge cells.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "grainflow/core/vec3.hpp"

namespace gf::dem {

struct CellGrid {
  core::Vec3 lo;                        // box corner [m]
  double inv_w[3] = {1.0, 1.0, 1.0};    // cells per metre along each axis [1/m]
  int n[3] = {1, 1, 1};                 // cells along each axis
  void make(const core::Vec3& lo_, const core::Vec3& hi_, double cut, std::int64_t max_cells) {
    lo = lo_;
    double c = cut;
    for (;;) {
      std::int64_t tot = 1;
      for (int d = 0; d < 3; ++d) {
        const double ext = hi_[d] - lo_[d];
        n[d] = std::max(1, static_cast<int>(std::floor(ext / c)));
        tot *= n[d];
      }
      if (tot <= max_cells) break;
      c *= 1.26;
    }
    for (int d = 0; d < 3; ++d) {
      const double ext = hi_[d] - lo_[d];
      inv_w[d] = ext > 0.0 ? n[d] / ext : 0.0;
    }
  }
  int coord(int d, double x) const {
    const int c = static_cast<int>((x - lo[d]) * inv_w[d]);
    return c < 0 ? 0 : (c >= n[d] ? n[d] - 1 : c);
  }
  int index(const core::Vec3& x) const { return coord(0, x.x) + n[0] * (coord(1, x.y) + n[1] * coord(2, x.z)); }
  int total() const { return n[0] * n[1] * n[2]; }
};

}  // namespace gf::dem
