// Shared helpers of the coupling tests: the glass-in-water case of
// docs/settling.md §6 and a robust root finder for force balances.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace gf::coupling::test {

inline constexpr double kRhoP = 2500.0;  // glass [kg/m^3], docs/settling.md §1
inline constexpr double kRhoF = 1000.0;  // water [kg/m^3]
inline constexpr double kNu = 1e-6;      // [m^2/s]
inline constexpr double kMu = kRhoF * kNu;
inline constexpr double kG = 9.81;       // [m/s^2]
inline constexpr double kPi = 3.14159265358979323846;

inline double sphere_volume(double d) { return kPi * d * d * d / 6.0; }

// All roots of f on [lo, hi]: scan a logarithmic grid of n points for sign
// changes, then bisect each bracket to machine precision (docs/settling.md §6 method).
inline std::vector<double> all_roots(const std::function<double(double)>& f, double lo, double hi, int n = 4000) {
  std::vector<double> roots;
  double x0 = lo, f0 = f(x0);
  for (int k = 1; k <= n; ++k) {
    const double x1 = lo * std::pow(hi / lo, double(k) / n);
    const double f1 = f(x1);
    if ((f0 < 0.0) != (f1 < 0.0)) {
      double a = x0, b = x1, fa = f0;
      for (int it = 0; it < 200 && b - a > 1e-15 * b; ++it) {
        const double m = 0.5 * (a + b), fm = f(m);
        if ((fm < 0.0) == (fa < 0.0)) { a = m; fa = fm; } else { b = m; }
      }
      roots.push_back(0.5 * (a + b));
    }
    x0 = x1;
    f0 = f1;
  }
  return roots;
}

// Half a unit of the last printed digit of a table entry such as "0.007294" or "3.27".
inline double half_last_digit(const std::string& s) {
  const auto dot = s.find('.');
  const auto e = s.find_first_of("eE");
  int decimals = dot == std::string::npos ? 0 : int((e == std::string::npos ? s.size() : e) - dot - 1);
  double scale = std::pow(10.0, -decimals);
  if (e != std::string::npos) scale *= std::pow(10.0, std::stod(s.substr(e + 1)));
  return 0.5 * scale;
}

}  // namespace gf::coupling::test

#include "grainflow/cfd/vans_solver.hpp"
#include "grainflow/core/rng.hpp"
#include "grainflow/dem/particle_store.hpp"
#include "grainflow/grid/block_field.hpp"
#include "grainflow/parallel/decomposition.hpp"

namespace gf::coupling::test {

// Water (docs/settling.md §1) with the modified pressure and no gravity, every side of type `side`.
inline cfd::VansConfig water_config(cfd::VansModel model, cfd::BcType side) {
  cfd::VansConfig fc;
  fc.rho_f = kRhoF;
  fc.nu_f = kNu;
  fc.model = model;
  fc.pressure = cfd::PressureForm::modified;
  fc.gravity = {0, 0, 0};
  for (auto& b : fc.bc) b.type = side;
  return fc;
}

// The same in a laterally periodic column with a uniform inflow U [m/s] through z_lo and an outlet at z_hi.
inline cfd::VansConfig inflow_column_config(cfd::VansModel model, double U) {
  cfd::VansConfig fc = water_config(model, cfd::BcType::periodic);
  fc.bc[4].type = cfd::BcType::inlet;
  fc.bc[4].velocity = {0, 0, U};
  fc.bc[5].type = cfd::BcType::outlet;
  return fc;
}

struct P {
  core::Vec3 x, v;
  double r;
};

// Particles that stress the split: random ones, ones exactly on block cut planes and cell faces, on a
// periodic corner (x = lo on every periodic axis, and just below hi), near non-periodic walls.
inline std::vector<P> tricky_particles(const parallel::Decomposition& dc, double r, int n_random, std::uint64_t seed) {
  std::vector<P> ps;
  core::Rng rng(seed);
  const auto lo = dc.grid().lo(), hi = dc.grid().hi();
  auto rnd_v = [&] { return core::Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}; };
  for (int k = 0; k < n_random; ++k)
    ps.push_back({{rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z)}, rnd_v(),
                  r * rng.uniform(0.7, 1.0)});
  const auto& g = dc.grid();
  ps.push_back({lo, rnd_v(), r});  // corner
  ps.push_back({{std::nextafter(hi.x, lo.x), std::nextafter(hi.y, lo.y), std::nextafter(hi.z, lo.z)}, rnd_v(), r});
  ps.push_back({{g.face(0, g.n(0) / 2), g.face(1, g.n(1) / 3), g.centre(2, g.n(2) / 2)}, rnd_v(), r});  // on faces
  ps.push_back({{g.face(0, 1), g.face(1, 1), g.face(2, 1)}, rnd_v(), r});                                  // on a vertex
  ps.push_back({{0.5 * (lo.x + hi.x), lo.y + 0.3 * r, hi.z - 0.2 * r}, rnd_v(), r});                       // near sides
  // Just outside the periodic sides, as the DEM leaves particles between list rebuilds (non-periodic: inside).
  auto out = [&](int d, double v, double dv) { return dc.periodic()[d] ? v + dv : v - dv; };
  ps.push_back({{out(0, lo.x, -1e-7), out(1, hi.y, 1e-7), 0.5 * (lo.z + hi.z)}, rnd_v(), r});
  return ps;
}

// The particles of `ps` that this rank owns, in order.
inline dem::ParticleStore store_for_rank(const parallel::Decomposition& dc, int rank, const std::vector<P>& ps) {
  dem::ParticleStore s;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const core::Vec3 x = dc.wrap(ps[k].x);
    if (dc.rank_of_point(x) != rank) continue;
    // Keep the position as given (the DEM wraps lazily, so owned particles may sit just outside a periodic side).
    s.add(static_cast<std::int64_t>(k), 0, ps[k].r, 1.0, ps[k].x, ps[k].v, {});
  }
  return s;
}

// Value of a (global, wrapped) cell from a field on the given decomposition's local blocks, or false.
template <class T>
bool cell_value(const parallel::Decomposition& dc, const grid::BlockField<T>& f, int i, int j, int k, int c, T& out) {
  for (int b = 0; b < f.num_blocks(); ++b)
    if (f.box(b).contains(i, j, k)) {
      out = f.view(b)(i, j, k, c);
      return true;
    }
  return false;
}

}  // namespace gf::coupling::test
