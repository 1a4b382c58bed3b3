#include "grainflow/cfd/fluid_regions.hpp"

#include "grainflow/grid/for_each_cell.hpp"

namespace gf::cfd {

FluidRegions label_fluid_regions(std::array<int, 3> shape, std::array<bool, 3> periodic,
                                 const std::vector<grid::IndexBox>& solid, const BoundarySet& bcs) {
  FluidRegions r;
  r.shape = shape;
  const std::size_t nx = shape[0], ny = shape[1], nz = shape[2];
  const std::size_t ncell = nx * ny * nz;
  r.label.assign(ncell, -2);  // -2 fluid not yet visited
  const grid::IndexBox all{{0, 0, 0}, shape};
  for (const auto& b0 : solid) {
    const auto b = b0.intersect(all);
    if (b.empty()) continue;
    grid::for_each_cell(b, [&](int i, int j, int k) { r.label[(k * ny + j) * nx + i] = -1; });
  }
  std::vector<std::size_t> stack;
  int next = 0;
  for (std::size_t start = 0; start < ncell; ++start) {
    if (r.label[start] != -2) continue;
    bool open = false;
    std::int64_t count = 0;
    r.label[start] = next;
    r.first.push_back({static_cast<int>(start % nx), static_cast<int>((start / nx) % ny), static_cast<int>(start / (nx * ny))});
    stack.push_back(start);
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      ++count;
      const int idx[3] = {static_cast<int>(c % nx), static_cast<int>((c / nx) % ny), static_cast<int>(c / (nx * ny))};
      for (int d = 0; d < 3; ++d)
        for (int s = -1; s <= 1; s += 2) {
          int q[3] = {idx[0], idx[1], idx[2]};
          q[d] += s;
          if (q[d] < 0 || q[d] >= shape[d]) {
            if (periodic[d]) {
              q[d] = (q[d] + shape[d]) % shape[d];
            } else {
              if (is_pressure_bc(bcs[2 * d + (s > 0 ? 1 : 0)].type) && shape[d] > 0) open = true;
              continue;
            }
          }
          const std::size_t qc = (static_cast<std::size_t>(q[2]) * ny + q[1]) * nx + q[0];
          if (r.label[qc] == -2) {
            r.label[qc] = next;
            stack.push_back(qc);
          }
        }
    }
    r.singular.push_back(!open);
    r.cells.push_back(count);
    ++next;
  }
  return r;
}

}  // namespace gf::cfd
