#include "grainflow/coupling/interpolation.hpp"

#include <array>
#include <utility>

#include "grainflow/core/error.hpp"
#include "grainflow/core/named.hpp"

namespace gf::coupling {

namespace {
constexpr std::array<core::Named<Interpolation>, 2> kInterpolation{
    {{"none", Interpolation::none}, {"trilinear", Interpolation::trilinear}}};
}  // namespace

Interpolation interpolation_from_name(const std::string& name) {
  return core::from_name(kInterpolation, "coupling.interpolation", name);
}
std::vector<std::string> interpolation_names() { return core::names_of(kInterpolation); }

Interpolator::Interpolator(const parallel::Decomposition& decomp, int rank, Interpolation mode)
    : decomp_(decomp), geo_(decomp), mode_(mode), rank_(rank) {
  local_index_.assign(decomp.blocks().size(), -1);
  const auto lb = decomp.local_blocks(rank);
  for (std::size_t k = 0; k < lb.size(); ++k) local_index_[lb[k]] = static_cast<int>(k);
}

int Interpolator::local_block_of(const core::Vec3& x) const {
  const int b = decomp_.block_of_point(x);
  const int l = b < 0 ? -1 : local_index_[b];
  if (l < 0) throw core::Error("Interpolator: point not in a block of rank " + std::to_string(rank_));
  return l;
}

double Interpolator::at(grid::FieldView<const double> f, const core::Vec3& x, int c) const {
  if (mode_ == Interpolation::none) return f(geo_.cell(0, x.x), geo_.cell(1, x.y), geo_.cell(2, x.z), c);
  int i0[3];
  double t[3];
  int lo[3], hi[3];
  for (int d = 0; d < 3; ++d) {
    geo_.bracket(d, x[d], i0[d], t[d]);
    lo[d] = geo_.fold(d, i0[d]);  // zero gradient at walls: the mirror image is the first cell itself
    hi[d] = geo_.fold(d, i0[d] + 1);
  }
  // Trilinear blend of the 8 surrounding centres, docs/theory/forces.md §6.1 (same weights as the trilinear void fraction, §5.4).
  double v = 0.0;
  for (int kk = 0; kk < 2; ++kk)
    for (int jj = 0; jj < 2; ++jj)
      for (int ii = 0; ii < 2; ++ii) {
        const double w = (ii ? t[0] : 1.0 - t[0]) * (jj ? t[1] : 1.0 - t[1]) * (kk ? t[2] : 1.0 - t[2]);
        v += w * f(ii ? hi[0] : lo[0], jj ? hi[1] : lo[1], kk ? hi[2] : lo[2], c);
      }
  return v;
}

void Interpolator::to_particles(const dem::ParticleStore& p, const grid::BlockField<double>& f,
                                std::vector<double>& out) const {
  to_particles(p, std::vector<const grid::BlockField<double>*>{&f}, std::vector<std::vector<double>*>{&out});
}

void Interpolator::to_particles(const dem::ParticleStore& p, const std::vector<const grid::BlockField<double>*>& fields,
                                const std::vector<std::vector<double>*>& out) const {
  if (fields.size() != out.size()) throw core::Error("Interpolator::to_particles: fields and outputs differ in number");
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (mode_ == Interpolation::trilinear && fields[k]->ghost() < 1)
      throw core::Error("Interpolator: trilinear interpolation needs a field with at least one ghost layer");
    out[k]->resize(std::size_t(p.n_local) * fields[k]->ncomp());
  }
  for (int i = 0; i < p.n_local; ++i) {
    const core::Vec3 x = decomp_.wrap(p.x[i]);  // the DEM wraps lazily
    const int b = local_block_of(x);
    // Corner cells and trilinear weights of the 8 surrounding centres, docs/theory/forces.md §6.1 (the weights of the trilinear
    // void fraction, void_fraction.md §4.4); zero gradient at walls (the mirror image is the first cell itself).
    int cell[8][3];
    double w[8];
    int nw = 8;
    if (mode_ == Interpolation::none) {
      nw = 1;
      cell[0][0] = geo_.cell(0, x.x);
      cell[0][1] = geo_.cell(1, x.y);
      cell[0][2] = geo_.cell(2, x.z);
      w[0] = 1.0;
    } else {
      int lo[3], hi[3];
      double t[3];
      for (int d = 0; d < 3; ++d) {
        int i0;
        geo_.bracket(d, x[d], i0, t[d]);
        lo[d] = geo_.fold(d, i0);
        hi[d] = geo_.fold(d, i0 + 1);
      }
      int m = 0;
      for (int kk = 0; kk < 2; ++kk)
        for (int jj = 0; jj < 2; ++jj)
          for (int ii = 0; ii < 2; ++ii, ++m) {
            w[m] = (ii ? t[0] : 1.0 - t[0]) * (jj ? t[1] : 1.0 - t[1]) * (kk ? t[2] : 1.0 - t[2]);
            cell[m][0] = ii ? hi[0] : lo[0];
            cell[m][1] = jj ? hi[1] : lo[1];
            cell[m][2] = kk ? hi[2] : lo[2];
          }
    }
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const auto v = std::as_const(*fields[k]).view(b);
      const int nc = fields[k]->ncomp();
      double* o = out[k]->data() + std::size_t(i) * nc;
      for (int c = 0; c < nc; ++c) {
        double s = 0.0;
        for (int m = 0; m < nw; ++m) s += w[m] * v(cell[m][0], cell[m][1], cell[m][2], c);
        o[c] = s;
      }
    }
  }
}

}  // namespace gf::coupling
