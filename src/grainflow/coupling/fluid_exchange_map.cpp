#include "grainflow/coupling/fluid_exchange_map.hpp"

#include <algorithm>

#include "grainflow/coupling/cell_geometry.hpp"
#include "grainflow/grid/for_each_cell.hpp"

namespace gf::coupling {

FluidExchangeMap::FluidExchangeMap(const parallel::Decomposition& decomp, int rank, const cfd::VansSolver& fluid)
    : decomp_(decomp),
      rank_(rank),
      model_a_(fluid.config().model == cfd::VansModel::A),
      periodic_(decomp.periodic()),
      regions_(fluid.regions()),
      geo_(decomp) {
  const auto& g = decomp.grid();
  for (int d = 0; d < 3; ++d) n_[d] = g.n(d);
  two_d_ = n_[2] == 1;  // the solver's 2-D mode: no z momentum
  share_ = grid::BlockField<double>(decomp.local_boxes(rank), 1, 3, 0.0);
  face_w_ = grid::BlockField<double>(decomp.local_boxes(rank), 1, 6, 0.0);
  for (int b = 0; b < share_.num_blocks(); ++b) {
    const auto v = share_.view(b);
    const auto fw = face_w_.view(b);
    const auto& bx = share_.box(b);
    grid::for_each_cell(bx, [&](int i, int j, int k) {
      const double V = g.cell_volume(i, j, k);
      for (int d = 0; d < 3; ++d) {
        double s = 0.0;
        for (int h = 0; h < 2; ++h) {
          std::array<int, 3> q{i, j, k};
          q[d] += h;
          const double w = solved(d, q) ? face_volume(d, q) / V : 0.0;
          fw(i, j, k, 2 * d + h) = w;
          s += 0.5 * w;
        }
        v(i, j, k, d) = s;
      }
    });
  }
}

bool FluidExchangeMap::solved(int d, std::array<int, 3> q) const {
  if (two_d_ && d == 2) return false;
  if (!periodic_[d] && (q[d] <= 0 || q[d] >= n_[d])) return false;  // wall, inlet or pressure side
  auto fluid = [&](std::array<int, 3> c) {
    for (int e = 0; e < 3; ++e) {
      if (periodic_[e]) c[e] = ((c[e] % n_[e]) + n_[e]) % n_[e];
      else if (c[e] < 0 || c[e] >= n_[e]) return false;
    }
    return regions_.at(c[0], c[1], c[2]) >= 0;
  };
  std::array<int, 3> w = q;
  w[d] -= 1;
  return fluid(q) && fluid(w);  // a face touching a solid cell is fixed
}

double FluidExchangeMap::face_volume(int d, const std::array<int, 3>& q) const {
  const auto& g = decomp_.grid();
  double V = geo_.centre(d, q[d]) - geo_.centre(d, q[d] - 1);  // h_c: centre distance across the face
  for (int t = 0; t < 3; ++t)
    if (t != d) V *= g.width(t, geo_.wrapped(t, q[t]));
  return V;
}

void FluidExchangeMap::exchange_velocity(const cfd::VansSolver& fluid, const grid::BlockField<double>& alpha,
                                         grid::BlockField<double>& out) const {
  for (int b = 0; b < out.num_blocks(); ++b) {
    const auto o = out.view(b);
    const auto a = alpha.view(b);
    const auto fw = face_w_.view(b);
    const grid::FieldView<const double> u[3] = {fluid.u(0).view(b), fluid.u(1).view(b), fluid.u(2).view(b)};
    const auto& bx = out.box(b);
    grid::for_each_cell(bx, [&](int i, int j, int k) {
      const double ac = a(i, j, k);
      const double a_nb[3][2] = {{a(i - 1, j, k), a(i + 1, j, k)},
                                 {a(i, j - 1, k), a(i, j + 1, k)},
                                 {a(i, j, k - 1), a(i, j, k + 1)}};
      for (int d = 0; d < 3; ++d) {
        double s = 0.0;
        for (int h = 0; h < 2; ++h) {
          const double w = fw(i, j, k, 2 * d + h);  // V_F/V_c, 0 on faces the solver does not solve
          if (w == 0.0) continue;
          const double r = 0.5 * (ac + a_nb[d][h]) / ac;  // aF/α_c
          const double kappa = model_a_ ? 0.5 * r * r : 0.5 * r;  // the solver's series face K_pf
          const int q[3] = {i + (d == 0 ? h : 0), j + (d == 1 ? h : 0), k + (d == 2 ? h : 0)};
          s += kappa * w * u[d](q[0], q[1], q[2]);
        }
        o(i, j, k, d) = s;
      }
    });
  }
}

}  // namespace gf::coupling
