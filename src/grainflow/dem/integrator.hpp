// gf::dem::Integrator — velocity Verlet of the owned particles as LIGGGHTS
// `fix nve/sphere` (docs/theory/integration.md §2.2): half kicks of v and ω with the
// per-particle factors Δt/(2(m + c_VM ρ_f V)) (the implicit added mass of
// forces.md §6.5) and Δt/(2I) (0 for rotation-locked particles), the drift x += Δt v,
// and frozen particles left out (contact.md §1.8).
#pragma once

#include <vector>

#include "grainflow/dem/particle_store.hpp"

namespace gf::dem {

class Integrator {
 public:
  // dt [s]; added_mass_density: c_VM ρ_f [kg/m^3] (0: none).
  Integrator(double dt, double added_mass_density) : dt_(dt), added_mass_density_(added_mass_density) {}

  // Recomputes the factors of the owned particles of p; call whenever their
  // order, masses, radii or flags change.
  void refresh(const ParticleStore& p);
  // v += F Δt/(2m'), ω += T Δt/(2I) and, with drift, x += Δt v, for the owned,
  // non-frozen particles. Each particle on its own: the result is independent
  // of `threads` (> 1 splits the loop over OpenMP threads).
  void half_kick(ParticleStore& p, bool drift, int threads) const;

 private:
  double dt_;                  // [s]
  double added_mass_density_;  // c_VM ρ_f [kg/m^3]
  std::vector<double> half_dt_over_m_, half_dt_over_I_;  // Δt/(2m) [s/kg], Δt/(2I) [s/(kg m^2)]
};

}  // namespace gf::dem
