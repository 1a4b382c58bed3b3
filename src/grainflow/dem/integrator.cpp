// Integrator: the velocity-Verlet half kick and its per-particle factors.
#include "grainflow/dem/integrator.hpp"

#include <cstdint>

#include "grainflow/core/vec3.hpp"
#include "grainflow/dem/hertz_mindlin_kernel.hpp"

namespace gf::dem {

using core::Vec3;

void Integrator::refresh(const ParticleStore& p) {
  const int n = p.n_local;
  const double h = 0.5 * dt_;
  half_dt_over_m_.resize(n);
  half_dt_over_I_.resize(n);
  for (int i = 0; i < n; ++i) {
    const double r = p.radius[i];
    half_dt_over_m_[i] = h / (p.mass[i] + added_mass_density_ * (4.0 / 3.0) * kPi * r * r * r);  // docs/theory/forces.md §6.5
    half_dt_over_I_[i] = (p.flags[i] & kFixedRotation) ? 0.0 : h / (0.4 * p.mass[i] * p.radius[i] * p.radius[i]);
  }
}

void Integrator::half_kick(ParticleStore& p, bool drift, int threads) const {
  const int n = p.n_local;
  const double dt = dt_;
  Vec3* __restrict x = p.x.data();
  Vec3* __restrict v = p.v.data();
  Vec3* __restrict w = p.omega.data();
  const Vec3* __restrict f = p.f.data();
  const Vec3* __restrict T = p.torque.data();
  const double* __restrict hm = half_dt_over_m_.data();
  const double* __restrict hI = half_dt_over_I_.data();
  const std::uint8_t* __restrict fl = p.flags.data();
#if defined(GF_HAVE_OPENMP)
#pragma omp parallel for if (threads > 1) num_threads(threads) schedule(static)
#endif
  for (int i = 0; i < n; ++i) {
    if (fl[i] & kFrozen) continue;  // frozen: not integrated (docs/theory/contact.md §1.8)
    v[i] += f[i] * hm[i];
    w[i] += T[i] * hI[i];
    if (drift) x[i] += v[i] * dt;
  }
}

}  // namespace gf::dem
