// gf::coupling::VoidFraction — α_f = 1 − (1/V_c) Σ_i w_ic V_p,i with the
// alphaMin floor (docs/theory/void_fraction.md §4.1), the cell-averaged particle velocity
// (exchange.md §7.7) and the time derivative ∂α_f/∂t between coupling steps (§4.7), all on
// the exact fixed-point deposition of deposition.hpp: bitwise the same for any
// split of the domain, and Σ_c (1 − α_f) V_c = Σ_i V_p to fixed-point
// resolution when nothing is clipped.
// Docs: docs/models/void_fraction/<model>.md.
#pragma once

#include <cstdint>

#include "grainflow/coupling/deposition.hpp"
#include "grainflow/coupling/exchange.hpp"

namespace gf::coupling {

// Rank-local numbers of one void-fraction evaluation (all-reduce them with parallel::Comm if needed).
struct VoidFractionReport {
  double particle_volume = 0.0;  // Σ_c Σ_i w_ic V_p,i over owned cells [m^3]
  double lost_volume = 0.0;      // volume removed by the alphaMin floor (CFDEMcoupling "tooMuch") [m^3]
  int clipped_cells = 0;         // cells where the floor acted
  double alpha_min_seen = 1.0;   // smallest α_f before clipping [-]
};

class VoidFraction {
 public:
  // alpha_min in (0, 1) (the schema's range); settings.r_max/bandwidth as for Deposition.
  VoidFraction(const parallel::Decomposition& decomp, const parallel::Comm& comm, DepositionSettings s,
               double alpha_min);

  const Deposition& deposition() const { return dep_; }
  double alpha_min() const { return alpha_min_; }
  double volume_unit() const { return vol_unit_; }  // fixed-point unit of the particle-volume field [m^3]

  // α_f on the interior cells of `alpha` (a field on this rank's local boxes, any ghost width, 1 component).
  // Collective. Also keeps Σ w V_p per cell (particle_volume()) for the caller.
  // With a smoother (docs/theory/exchange.md §7.6: α_p is smoothed like the exchange sums, before the alphaMin floor), the
  // solid fraction is diffused conservatively first.
  VoidFractionReport compute(const dem::ParticleStore& p, grid::BlockField<double>& alpha,
                             const Smoother* smoother = nullptr);
  // Σ_i w_ic V_p,i per cell in fixed point (unit volume_unit()), from the last compute().
  const grid::BlockField<std::int64_t>& particle_volume() const { return vol_; }

  // Volume-weighted ("dense") mean particle velocity ū_p = Σ w V v / Σ w V (docs/theory/exchange.md §7.7) on the interior of
  // u_p (3 components); cells without particles get 0. Collective.
  void mean_particle_velocity(const dem::ParticleStore& p, grid::BlockField<double>& u_p);

 private:
  Deposition dep_;
  double alpha_min_;
  double vol_unit_;
  grid::BlockField<std::int64_t> vol_;
  grid::BlockField<std::int64_t> mom_;
  grid::BlockField<double> alpha_p_;  // solid fraction for smoothing (ghost 1)
  std::vector<double> values_;
};

// ∂α_f/∂t = (α_next − α_prev)/Δt_c on interior cells (docs/theory/void_fraction.md §4.7); the fluid blends α_f linearly over the
// interval (coupling_loop.md §10.3), so this is also the rate of the blended field. dt_c > 0.
void void_fraction_rate(const grid::BlockField<double>& alpha_prev, const grid::BlockField<double>& alpha_next,
                        double dt_c, grid::BlockField<double>& rate);

}  // namespace gf::coupling
