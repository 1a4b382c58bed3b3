#include "grainflow/coupling/void_fraction.hpp"

#include <algorithm>

#include "grainflow/core/error.hpp"
#include "grainflow/grid/for_each_cell.hpp"
#include "grainflow/parallel/fixed_point.hpp"

namespace gf::coupling {

namespace {
double min_cell_volume(const grid::Grid& g) {
  double m = 1e300;
  for (int d = 0; d < 3; ++d) {
    double w = 1e300;
    for (int i = 0; i < g.n(d); ++i) w = std::min(w, g.width(d, i));
    m = (d == 0 ? w : m * w);
  }
  return m;
}

void check_field(const char* what, const grid::BlockField<double>& f, const parallel::Decomposition& dc, int rank,
                 int ncomp) {
  const auto boxes = dc.local_boxes(rank);
  bool ok = f.num_blocks() == static_cast<int>(boxes.size()) && f.ncomp() == ncomp;
  for (int b = 0; ok && b < f.num_blocks(); ++b) ok = f.box(b) == boxes[b];
  if (!ok)
    throw core::Error(std::string("coupling: field ") + what + " is not on this rank's blocks with " +
                      std::to_string(ncomp) + " component(s)");
}
}  // namespace

VoidFraction::VoidFraction(const parallel::Decomposition& decomp, const parallel::Comm& comm,
                           DepositionSettings s, double alpha_min)
    : dep_(decomp, comm, s), alpha_min_(alpha_min), vol_unit_(min_cell_volume(decomp.grid())) {
  core::require_range("coupling.alpha_min", alpha_min, 0.0, 1.0, true, true, "-");
  vol_ = dep_.make_field(1);
  mom_ = dep_.make_field(4);
}

VoidFractionReport VoidFraction::compute(const dem::ParticleStore& p, grid::BlockField<double>& alpha,
                                         const Smoother* smoother) {
  const auto& dc = dep_.decomposition();
  check_field("alpha_f", alpha, dc, dep_.rank(), 1);
  values_.resize(p.n_local);
  for (int i = 0; i < p.n_local; ++i) {
    const double r = p.radius[i];
    values_[i] = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;  // V_p = π d³/6
  }
  dep_.deposit(p, values_, {vol_unit_}, vol_);
  VoidFractionReport rep;
  const auto& g = dc.grid();
  const bool smooth = smoother && smoother->steps() > 0;
  if (smooth) {
    if (alpha_p_.num_blocks() == 0) alpha_p_ = grid::BlockField<double>(dc.local_boxes(dep_.rank()), 1, 1, 0.0);
    for (int b = 0; b < alpha_p_.num_blocks(); ++b) {
      const auto ap = alpha_p_.view(b);
      const auto v = vol_.view(b);
      const auto& bx = alpha_p_.box(b);
      grid::for_each_cell(bx, [&](int i, int j, int k) {
        ap(i, j, k) = parallel::from_fixed(v(i, j, k), vol_unit_) / g.cell_volume(i, j, k);
      });
    }
    smoother->apply(alpha_p_);  // conservative: Σ α_p V_c kept to round-off (docs/theory/exchange.md §7.6)
  }
  for (int b = 0; b < alpha.num_blocks(); ++b) {
    const auto a = alpha.view(b);
    const auto v = vol_.view(b);
    const auto& bx = alpha.box(b);
    grid::for_each_cell_in_order(bx, [&](int i, int j, int k) {
      const double Vc = g.cell_volume(i, j, k);
      const double Vp = smooth ? alpha_p_.view(b)(i, j, k) * Vc : parallel::from_fixed(v(i, j, k), vol_unit_);
      const double af = 1.0 - Vp / Vc;  // docs/theory/void_fraction.md §4.1
      rep.particle_volume += Vp;
      rep.alpha_min_seen = std::min(rep.alpha_min_seen, af);
      if (af < alpha_min_) {  // floor; the excess is lost and reported (docs/theory/void_fraction.md §4.1)
        rep.lost_volume += (alpha_min_ - af) * Vc;
        ++rep.clipped_cells;
        a(i, j, k) = alpha_min_;
      } else {
        a(i, j, k) = af;
      }
    });
  }
  return rep;
}

void VoidFraction::mean_particle_velocity(const dem::ParticleStore& p, grid::BlockField<double>& u_p) {
  const auto& dc = dep_.decomposition();
  check_field("u_p", u_p, dc, dep_.rank(), 3);
  values_.resize(std::size_t(p.n_local) * 4);
  for (int i = 0; i < p.n_local; ++i) {
    const double r = p.radius[i];
    const double Vp = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
    values_[4 * i] = Vp;
    for (int d = 0; d < 3; ++d) values_[4 * i + 1 + d] = Vp * p.v[i][d];  // V_p v, docs/theory/exchange.md §7.7 (dense)
  }
  // Units: the cell volume, and cell volume × 1 m/s for V v (velocities O(1) m/s; range ±8e6 m/s).
  dep_.deposit(p, values_, {vol_unit_, vol_unit_, vol_unit_, vol_unit_}, mom_);
  for (int b = 0; b < u_p.num_blocks(); ++b) {
    const auto u = u_p.view(b);
    const auto m = mom_.view(b);
    const auto& bx = u_p.box(b);
    grid::for_each_cell(bx, [&](int i, int j, int k) {
      const std::int64_t qv = m(i, j, k, 0);
      for (int d = 0; d < 3; ++d)
        u(i, j, k, d) = qv > 0 ? static_cast<double>(m(i, j, k, 1 + d)) / static_cast<double>(qv) : 0.0;
    });
  }
}

void void_fraction_rate(const grid::BlockField<double>& alpha_prev, const grid::BlockField<double>& alpha_next,
                        double dt_c, grid::BlockField<double>& rate) {
  core::require_positive("coupling interval", dt_c, "s");
  for (int b = 0; b < rate.num_blocks(); ++b) {
    const auto r = rate.view(b);
    const auto a0 = alpha_prev.view(b);
    const auto a1 = alpha_next.view(b);
    const auto& bx = rate.box(b);
    grid::for_each_cell(bx, [&](int i, int j, int k) {
      r(i, j, k) = (a1(i, j, k) - a0(i, j, k)) / dt_c;  // docs/theory/void_fraction.md §4.7
    });
  }
}

}  // namespace gf::coupling
