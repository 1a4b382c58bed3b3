// gf::grid::Grid — the global Cartesian grid: face coordinates per axis
// (uniform or stretched), cell centres and widths. Every rank holds the whole
// (1-D per axis) description; fields are stored per block (block_field.hpp).
#pragma once

#include <array>
#include <vector>

#include "grainflow/core/vec3.hpp"
#include "grainflow/grid/index_box.hpp"

namespace gf::grid {

class Grid {
 public:
  Grid() = default;
  // faces[d] holds n_d + 1 strictly increasing face coordinates [m].
  explicit Grid(std::array<std::vector<double>, 3> faces);
  static Grid uniform(const core::Vec3& lo, const core::Vec3& hi, const std::array<int, 3>& n);

  int n(int d) const { return static_cast<int>(faces_[d].size()) - 1; }
  std::array<int, 3> shape() const { return {n(0), n(1), n(2)}; }
  IndexBox box() const { return {{0, 0, 0}, {n(0), n(1), n(2)}}; }
  double face(int d, int i) const { return faces_[d][i]; }             // [m]
  double centre(int d, int i) const { return 0.5 * (faces_[d][i] + faces_[d][i + 1]); }  // [m]
  double width(int d, int i) const { return faces_[d][i + 1] - faces_[d][i]; }          // [m]
  double cell_volume(int i, int j, int k) const { return width(0, i) * width(1, j) * width(2, k); }  // [m^3]
  core::Vec3 lo() const { return {faces_[0].front(), faces_[1].front(), faces_[2].front()}; }
  core::Vec3 hi() const { return {faces_[0].back(), faces_[1].back(), faces_[2].back()}; }
  bool is_uniform(int d) const { return uniform_[d]; }
  const std::vector<double>& faces(int d) const { return faces_[d]; }

  // Index of the cell holding coordinate x along axis d; values outside the
  // grid give -1 or n(d) (callers wrap periodic coordinates first); NaN gives
  // -1. A value on a face belongs to the cell above it (docs/theory/void_fraction.md §4.3).
  int locate(int d, double x) const;

 private:
  std::array<std::vector<double>, 3> faces_;
  std::array<bool, 3> uniform_{false, false, false};
};

}  // namespace gf::grid
