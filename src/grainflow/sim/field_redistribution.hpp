// gf::sim::redistribute_field — a cell field moved from one block layout of
// the run's grid to another (the cut planes moved by load balancing), value
// for value: every cell of the new blocks, ghosts included, gets the value its
// owner held in the old layout, so a coupled run continues from the same fluid
// state. Used by Simulation::rebalance(); docs/decisions/0002-determinism.md.
#pragma once

#include "grainflow/grid/block_field.hpp"
#include "grainflow/parallel/comm.hpp"
#include "grainflow/parallel/decomposition.hpp"

namespace gf::sim {

// `f` lives on from.local_boxes(rank); the result on to.local_boxes(rank),
// with f's ghost width and components (collective: call on every rank).
//
// Owner of a cell of a new block's padded box: wrap it along periodic axes;
// an interior cell is owned by the old block holding it (so an inter-block
// ghost gets the value a halo fill would give it); a ghost outside a
// non-periodic side is owned by the old block holding the nearest interior
// cell (the cell clamped into the grid), whose own ghost layer holds the
// boundary value there. Bytes are copied, so -0.0 and NaN survive as they are.
grid::BlockField<double> redistribute_field(const grid::BlockField<double>& f, const parallel::Decomposition& from,
                                            const parallel::Decomposition& to, const parallel::Comm& comm);

}  // namespace gf::sim
