// gf::coupling::Exchange — per-particle drag coefficients and exchanged forces
// turned into the fluid's cell fields (docs/theory/exchange.md §7.1), with the same
// stencil as the void fraction (deposition.hpp), so the exchange is exactly
// conservative:  K_pf = (1/V_c) Σ w K_p,  U_s = Σ w K_p v / Σ w K_p,
//   f_exp = −(1/V_c) Σ w [F − K_p U_c]   (the VansSolver input: the fluid
// gets −K_pf u + f_exp, so at u = U_c its source is −(1/V_c) Σ w F).
// Explicit coupling: K_pf = 0 and f_exp = −(1/V_c) Σ w F. Optional smoothing
// (docs/theory/exchange.md §7.6): the summed densities Σ w K_p/V, Σ w K_p v/V and Σ w F/V are
// diffused conservatively before K_pf, U_s and f_exp are formed, so K_pf
// stays centred on its particles (no ring artefact).
// Docs: docs/models/forces/exchange.md.
#pragma once

#include <string>
#include <vector>

#include "grainflow/coupling/deposition.hpp"
#include "grainflow/parallel/halo.hpp"

namespace gf::coupling {

enum class CouplingScheme { explicit_, implicit };
CouplingScheme coupling_scheme_from_name(const std::string& name);  // "explicit" | "implicit"

// Conservative diffusion of cell densities (docs/theory/exchange.md §7.6, Eq. 4.12 ∂Θ/∂τ = ∇²Θ up to τ = T = l², i.e. the
// dissertation's D_smooth = l²/Δt over one interval): explicit flux-form steps, zero flux through
// non-periodic sides, so Σ_c Θ_c V_c is kept to round-off; its kernel is the Gaussian exp(−r²/(4 l²)).
// Deterministic cell by cell, hence the same for any split. f: this rank's local boxes, ghost ≥ 1.
double thread_cpu_seconds();  // CPU time of the calling thread [s] (stage clocks of the coupler)

class Smoother {
 public:
  Smoother(const parallel::Decomposition& decomp, const parallel::Comm& comm, double length);
  double length() const { return l_; }
  int steps() const { return n_steps_; }
  void apply(grid::BlockField<double>& f) const;
  double seconds() const { return seconds_; }          // wall time spent in apply() so far [s]
  double cpu_seconds() const { return cpu_seconds_; }  // CPU time of the calling thread in apply() [s]

 private:
  parallel::Decomposition decomp_;
  parallel::Halo halo_;
  double l_ = 0.0;
  int n_steps_ = 0;
  double dtau_ = 0.0;
  mutable double seconds_ = 0.0, cpu_seconds_ = 0.0;
};

struct ExchangeFields {
  grid::BlockField<double> K_pf;   // [kg m^-3 s^-1], 1 component, interior
  grid::BlockField<double> U_s;    // drag-weighted particle velocity [m/s], 3 components, interior
  grid::BlockField<double> f_exp;  // explicit force density for the fluid [N/m^3], 3 components, interior
};

class Exchange {
 public:
  // K_unit, F_unit: fixed-point units of K_p [kg/s] and F [N] (choose a typical particle's values, e.g.
  // 3π μ_f d_p and its submerged weight; range ±8e6 units per cell). smoothing_length 0 = off.
  Exchange(const Deposition& dep, const parallel::Comm& comm, CouplingScheme scheme, double K_unit, double F_unit,
           double smoothing_length = 0.0);

  CouplingScheme scheme() const { return scheme_; }
  // Fields on this rank's local boxes (ghost 1) to be filled by compute().
  ExchangeFields make_fields() const;
  // K_p[i], F[i]: the drag coefficient and the exchanged force of owned particle i; U_cell: the fluid
  // velocity the implicit term −K_pf u multiplies, per cell (3 components, interior read; the cell-centred
  // velocity, or FluidExchangeMap::exchange_velocity for an exact balance). share: the fraction φ_c,d of
  // f_exp the fluid applies per cell and axis (FluidExchangeMap::share; null = 1); f_exp is divided by it
  // so that the fluid applies V_c f_exp in full (a cell with φ = 0 cannot pass a force on that axis: 0).
  // Collective.
  void compute(const dem::ParticleStore& p, const std::vector<double>& K_p, const std::vector<core::Vec3>& F,
               const grid::BlockField<double>& U_cell, ExchangeFields& out,
               const grid::BlockField<double>* share = nullptr);
  // The smoother applied to the summed fields (docs/theory/exchange.md §7.6); its transpose applies to gathers from them.
  const Smoother& smoother() const { return smoother_; }
  // Σ_c V_c (S_F,c), the deposited total exchanged force on this rank's cells after compute() [N]
  // (equals Σ_i F_i to fixed-point resolution, before any smoothing).
  core::Vec3 deposited_force() const;

 private:
  const Deposition& dep_;
  CouplingScheme scheme_;
  double K_unit_, F_unit_;
  std::vector<double> values_;
  grid::BlockField<std::int64_t> sums_;
  grid::BlockField<double> dens_;
  Smoother smoother_;
};

}  // namespace gf::coupling
