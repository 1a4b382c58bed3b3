#include "grainflow/coupling/exchange.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>

#include "grainflow/core/error.hpp"
#include "grainflow/grid/for_each_cell.hpp"
#include "grainflow/parallel/fixed_point.hpp"

namespace gf::coupling {

CouplingScheme coupling_scheme_from_name(const std::string& name) {
  if (name == "explicit") return CouplingScheme::explicit_;
  if (name == "implicit") return CouplingScheme::implicit;
  throw core::InputError("coupling.coupling", "\"" + name + "\"", "one of \"explicit\" \"implicit\"", "",
                         "unknown momentum-exchange scheme (docs/theory/exchange.md §7.1, §7.5)");
}

// ---- Smoother -------------------------------------------------------------------------------------

double thread_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

Smoother::Smoother(const parallel::Decomposition& decomp, const parallel::Comm& comm, double length)
    : decomp_(decomp), halo_(decomp, comm, 1), l_(length) {
  core::require_range("coupling.smoothing_length", length, 0.0, 1e300, false, true, "m");
  if (l_ == 0.0) return;
  // Stability of explicit diffusion: Δτ Σ_d 2/Δx_d² ≤ 1; take 90 % of it with the smallest widths.
  double s = 0.0;
  for (int d = 0; d < 3; ++d) {
    double w = 1e300;
    for (int i = 0; i < decomp.grid().n(d); ++i) w = std::min(w, decomp.grid().width(d, i));
    s += 2.0 / (w * w);
  }
  const double T = l_ * l_;  // pseudo-time T = l² (docs/theory/exchange.md §7.6: D_smooth = l²/Δt over Δt)
  n_steps_ = std::max(1, static_cast<int>(std::ceil(T * s / 0.9)));
  dtau_ = T / n_steps_;
}

void Smoother::apply(grid::BlockField<double>& f) const {
  if (n_steps_ == 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  if (f.ghost() < 1) throw core::Error("Smoother: field needs a ghost layer");
  const CellGeometry geo(decomp_);
  const auto& g = decomp_.grid();
  const int nc = f.ncomp();
  std::vector<std::vector<double>> next(f.num_blocks());
  for (int step = 0; step < n_steps_; ++step) {
    halo_.fill(f);
    for (int b = 0; b < f.num_blocks(); ++b) {
      const auto v = f.view(b);
      const auto& bx = f.box(b);
      next[b].resize(std::size_t(bx.volume()) * nc);
      std::size_t m = 0;
      grid::for_each_cell_in_order(bx, [&](int i, int j, int k) {
        const int c[3] = {i, j, k};
        const double V = g.cell_volume(i, j, k);
        for (int n = 0; n < nc; ++n, ++m) {
          // Σ over the 6 faces of A_f (Θ_nb − Θ)/(x_nb − x), in a fixed order (split-independent).
          double flux = 0.0;
          for (int d = 0; d < 3; ++d) {
            const double A = V / g.width(d, c[d]);
            for (int s = -1; s <= 1; s += 2) {
              const int nb = c[d] + s;
              if (!geo.periodic(d) && (nb < 0 || nb >= g.n(d))) continue;  // zero flux at walls
              int q[3] = {i, j, k};
              q[d] = nb;
              const double dist = std::abs(geo.centre(d, nb) - geo.centre(d, c[d]));
              flux += A * (v(q[0], q[1], q[2], n) - v(i, j, k, n)) / dist;
            }
          }
          next[b][m] = v(i, j, k, n) + dtau_ * flux / V;  // explicit Euler in pseudo-time
        }
      });
    }
    for (int b = 0; b < f.num_blocks(); ++b) {
      const auto v = f.view(b);
      const auto& bx = f.box(b);
      std::size_t m = 0;
      grid::for_each_cell_in_order(bx, [&](int i, int j, int k) {
        for (int n = 0; n < nc; ++n) v(i, j, k, n) = next[b][m++];
      });
    }
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cpu_seconds_ += thread_cpu_seconds() - c0;
}

// ---- Exchange -------------------------------------------------------------------------------------

Exchange::Exchange(const Deposition& dep, const parallel::Comm& comm, CouplingScheme scheme, double K_unit,
                   double F_unit, double smoothing_length)
    : dep_(dep),
      scheme_(scheme),
      K_unit_(K_unit),
      F_unit_(F_unit),
      smoother_(dep.decomposition(), comm, smoothing_length) {
  core::require_positive("exchange K_unit", K_unit, "kg/s");
  core::require_positive("exchange F_unit", F_unit, "N");
  sums_ = dep_.make_field(7);
  dens_ = grid::BlockField<double>(dep_.decomposition().local_boxes(dep_.rank()), 1, 7, 0.0);
}

ExchangeFields Exchange::make_fields() const {
  const auto boxes = dep_.decomposition().local_boxes(dep_.rank());
  return {grid::BlockField<double>(boxes, 1, 1, 0.0), grid::BlockField<double>(boxes, 1, 3, 0.0),
          grid::BlockField<double>(boxes, 1, 3, 0.0)};
}

void Exchange::compute(const dem::ParticleStore& p, const std::vector<double>& K_p, const std::vector<core::Vec3>& F,
                       const grid::BlockField<double>& U_cell, ExchangeFields& out,
                       const grid::BlockField<double>* share) {
  if (K_p.size() != std::size_t(p.n_local) || F.size() != std::size_t(p.n_local))
    throw core::Error("Exchange::compute: K_p/F sizes differ from the number of owned particles");
  values_.resize(std::size_t(p.n_local) * 7);
  const double Kv_unit = K_unit_;  // K_p v in units of K_unit × 1 m/s
  for (int i = 0; i < p.n_local; ++i) {
    double* v = &values_[std::size_t(i) * 7];
    v[0] = K_p[i];
    for (int d = 0; d < 3; ++d) v[1 + d] = K_p[i] * p.v[i][d];
    for (int d = 0; d < 3; ++d) v[4 + d] = F[i][d];
  }
  dep_.deposit(p, values_, {K_unit_, Kv_unit, Kv_unit, Kv_unit, F_unit_, F_unit_, F_unit_}, sums_);
  const auto& g = dep_.decomposition().grid();
  const double units[7] = {K_unit_, Kv_unit, Kv_unit, Kv_unit, F_unit_, F_unit_, F_unit_};
  for (int b = 0; b < dens_.num_blocks(); ++b) {
    const auto s = sums_.view(b);
    const auto d = dens_.view(b);
    const auto& bx = dens_.box(b);
    grid::for_each_cell(bx, [&](int i, int j, int k) {
      const double V = g.cell_volume(i, j, k);
      for (int n = 0; n < 7; ++n) d(i, j, k, n) = parallel::from_fixed(s(i, j, k, n), units[n]) / V;
    });
  }
  smoother_.apply(dens_);  // docs/theory/exchange.md §7.6: smooth the summed quantities, then form K_pf and U_s from them
  for (int b = 0; b < dens_.num_blocks(); ++b) {
    const auto d = dens_.view(b);
    const auto K = out.K_pf.view(b);
    const auto Us = out.U_s.view(b);
    const auto fe = out.f_exp.view(b);
    const auto U = U_cell.view(b);
    const grid::FieldView<const double> phi = share ? share->view(b) : grid::FieldView<const double>{};
    const auto& bx = dens_.box(b);
    grid::for_each_cell(bx, [&](int i, int j, int k) {
      const double sK = d(i, j, k, 0);
      for (int c = 0; c < 3; ++c) {
        const double sKv = d(i, j, k, 1 + c), sF = d(i, j, k, 4 + c);
        Us(i, j, k, c) = sK > 0.0 ? sKv / sK : 0.0;  // U_s = Σ w K v / Σ w K, docs/theory/exchange.md §7.1
        double f = scheme_ == CouplingScheme::implicit ? -(sF - U(i, j, k, c) * sK)  // −(1/V) Σ w [F − K_p U_c], docs/theory/exchange.md §7.1
                                                         : -sF;  // explicitCouple: −(1/V) Σ w F
        if (share) {
          // The fluid applies φ V f (faces at walls take no source): scale up, so it gets V f (docs/theory/exchange.md §7.4).
          const double s = phi(i, j, k, c);
          f = s > 0.0 ? f / s : 0.0;
        }
        fe(i, j, k, c) = f;
      }
      K(i, j, k) = scheme_ == CouplingScheme::implicit ? sK : 0.0;  // K_pf = (1/V) Σ w K_p, docs/theory/exchange.md §7.1
    });
  }
}

core::Vec3 Exchange::deposited_force() const {
  core::Vec3 t{};
  for (int b = 0; b < sums_.num_blocks(); ++b) {
    const auto s = sums_.view(b);
    const auto& bx = sums_.box(b);
    std::int64_t q[3] = {0, 0, 0};
    grid::for_each_cell_in_order(bx, [&](int i, int j, int k) {
      for (int c = 0; c < 3; ++c) q[c] += s(i, j, k, 4 + c);
    });
    for (int c = 0; c < 3; ++c) t[c] += parallel::from_fixed(q[c], F_unit_);
  }
  return t;
}

}  // namespace gf::coupling
