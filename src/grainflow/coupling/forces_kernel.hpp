// gf::coupling fluid–particle force kernels other than drag (docs/theory/forces.md §6):
// pressure gradient, viscous (deviatoric stress), Archimedes buoyancy and
// virtual mass. Stateless host/device functions on plain numbers; every force
// acts on the particle (docs/theory/README.md §0.2 sign convention).
// Docs: docs/models/forces/<name>.md.
#pragma once

#include "grainflow/core/vec3.hpp"

namespace gf::coupling {

// Drag F_D = K_p (u@p − v_p) [N], docs/theory/drag.md §5.1.
GF_HD inline core::Vec3 drag_force(double K_p, const core::Vec3& u, const core::Vec3& v) { return K_p * (u - v); }

// Pressure-gradient force F_Pr = −V_p ∇p [N] (Maxey & Riley 1983; docs/theory/forces.md §6.3, dissertation Eq. 2.2 corrected:
// its factor d_p³ is spurious). With modified pressure p̃ the gradient is ∇p̃. Model A only (docs/theory/vans.md §3.4).
GF_HD inline core::Vec3 pressure_gradient_force(double V_p, const core::Vec3& grad_p) { return -V_p * grad_p; }

// Viscous force F_visc = V_p ∇·τ [N], docs/theory/forces.md §6.4 (CFDEMcoupling viscForce). Model A only.
GF_HD inline core::Vec3 viscous_force(double V_p, const core::Vec3& div_tau) { return V_p * div_tau; }

// Archimedes buoyancy F_Ar = −ρ_f V_p g [N], docs/theory/forces.md §6.2 and docs/theory/vans.md §3.4 (b): the hydrostatic part that the
// modified pressure p̃ = p − ρ_f g·x removes from the fluid, given back to the particle.
GF_HD inline core::Vec3 archimedes_force(double rho_f, double V_p, const core::Vec3& g) { return -rho_f * V_p * g; }

// Virtual (added) mass F_VM = c_VM ρ_f V_p (Du/Dt − dv_p/dt) [N], c_VM = 0.5 (docs/theory/forces.md §6.5; the dissertation's
// Eq. 2.6 prints coefficient 1, an erratum). Split as docs/theory/forces.md states: the −dv_p/dt part is implicit, as
// the added mass m_add = c_VM ρ_f V_p in the translational update; this is the explicit Du/Dt part.
GF_HD inline double added_mass(double c_vm, double rho_f, double V_p) { return c_vm * rho_f * V_p; }
GF_HD inline core::Vec3 virtual_mass_explicit(double c_vm, double rho_f, double V_p, const core::Vec3& Du_Dt) {
  return c_vm * rho_f * V_p * Du_Dt;
}

}  // namespace gf::coupling
