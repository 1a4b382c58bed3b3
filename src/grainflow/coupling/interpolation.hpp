// gf::coupling::Interpolator — cell-centred fluid fields (u, α_f, ∇p, ∇·τ)
// at particle centres (docs/theory/forces.md §6.1): `none` takes the value of the cell
// holding the centre, `trilinear` blends the 8 surrounding cell centres and is
// continuous across faces. At a non-periodic side the missing neighbour is the
// mirror image of the first cell (zero gradient), the same fold as the
// deposition. Fields need one ghost layer filled (parallel::Halo::fill).
// Docs: docs/models/forces/interpolation.md.
#pragma once

#include <string>
#include <vector>

#include "grainflow/coupling/cell_geometry.hpp"
#include "grainflow/dem/particle_store.hpp"
#include "grainflow/grid/block_field.hpp"
#include "grainflow/parallel/decomposition.hpp"

namespace gf::coupling {

enum class Interpolation { none, trilinear };
Interpolation interpolation_from_name(const std::string& name);  // InputError("coupling.interpolation")
std::vector<std::string> interpolation_names();                  // registered names, [coupling] interpolation

class Interpolator {
 public:
  Interpolator(const parallel::Decomposition& decomp, int rank, Interpolation mode);

  Interpolation mode() const { return mode_; }
  // Local block index of the block holding x (throws core::Error if another rank owns it).
  int local_block_of(const core::Vec3& x) const;
  // Component c of f at x; `block` is the local block holding x.
  double at(grid::FieldView<const double> f, const core::Vec3& x, int c) const;
  core::Vec3 vec_at(grid::FieldView<const double> f, const core::Vec3& x) const {
    return {at(f, x, 0), at(f, x, 1), at(f, x, 2)};
  }
  // All components of f at every owned particle: out[i*ncomp + c]. f lives on this rank's local boxes.
  void to_particles(const dem::ParticleStore& p, const grid::BlockField<double>& f, std::vector<double>& out) const;
  // Several fields in one pass (the weights of a particle computed once): out[k] gets fields[k], as above.
  void to_particles(const dem::ParticleStore& p, const std::vector<const grid::BlockField<double>*>& fields,
                    const std::vector<std::vector<double>*>& out) const;

 private:
  parallel::Decomposition decomp_;
  CellGeometry geo_;
  Interpolation mode_;
  std::vector<int> local_index_;
  int rank_ = 0;
};

}  // namespace gf::coupling
