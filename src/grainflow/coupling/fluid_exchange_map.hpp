// gf::coupling::FluidExchangeMap — how the VANS solver turns the cell exchange fields into face sources,
// seen from the coupling side, so that the impulse the fluid takes equals the impulse the particles get
// (docs/theory/exchange.md §7.4, the impulse balance).
// The solver (cfd/vans_solver.hpp, vans_step.cpp) applies on each solved face F along d
//   s_F = −K_F u_F^{n+1} + ½ (f_P + f_W),   K_F = Σ_{c ∈ {P, W}} κ_cF K_c,
//   κ_cF = ½ aF/α_c (Model B) or ½ (aF/α_c)² (Model A), aF = ½ (α_P + α_W)   (its series face K_pf),
// over the face volume V_F = h_c × face area; wall, inlet, outlet and solid faces are not solved and take no
// source. Per cell and axis this is: the explicit density f_c enters with the share
//   φ_c,d = Σ_{solved d-faces of c} ½ V_F / V_c      (1 inside, ½ next to a wall),
// and the implicit term as −K_c Û_c,d with the exchange velocity
//   Û_c,d = Σ_{solved d-faces F of c} κ_cF V_F u_F / V_c   (≈ the cell-centred velocity).
// The coupler divides f by φ and gives the particles K_p Σ_c w_ic (Û^{n+1} − Û^n), which closes the balance
// to round-off (docs/models/forces/exchange.md). The rules mirror the solver's; the closed-box impulse test
// (tests/cpp/coupling/test_impulse_balance.cpp) fails if the two drift apart.
#pragma once

#include <array>
#include <vector>

#include "grainflow/cfd/vans_solver.hpp"
#include "grainflow/coupling/cell_geometry.hpp"
#include "grainflow/grid/block_field.hpp"
#include "grainflow/parallel/decomposition.hpp"

namespace gf::coupling {

class FluidExchangeMap {
 public:
  // fluid: the solver the exchange fields go to (its boundary types, solid cells, model type and grid).
  FluidExchangeMap(const parallel::Decomposition& decomp, int rank, const cfd::VansSolver& fluid);

  // φ_c,d on this rank's local boxes (3 components, interior) [-].
  const grid::BlockField<double>& share() const { return share_; }
  // Û_c,d from the solver's face velocities and the α_f it steps with (alpha: interior + one ghost layer
  // filled, the field handed to the solver) [m/s]; out: 3 components on the local boxes, interior written.
  void exchange_velocity(const cfd::VansSolver& fluid, const grid::BlockField<double>& alpha,
                         grid::BlockField<double>& out) const;
  // Whether the solver solves the momentum of the d-face at the low side of (unwrapped) cell q.
  bool solved(int d, std::array<int, 3> q) const;
  // Face volume V_F of that face [m^3].
  double face_volume(int d, const std::array<int, 3>& q) const;

 private:
  parallel::Decomposition decomp_;
  int rank_ = 0;
  bool model_a_ = false;
  std::array<bool, 3> periodic_{};
  std::array<int, 3> n_{};
  bool two_d_ = false;
  cfd::FluidRegions regions_;
  CellGeometry geo_;
  grid::BlockField<double> share_;
  grid::BlockField<double> face_w_;  // per cell: V_F/V_c of its low and high face per axis (0: not solved)
};

}  // namespace gf::coupling
