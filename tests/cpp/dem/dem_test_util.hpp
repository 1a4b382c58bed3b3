// Shared helpers of the DEM tests: glass of Plenker (2020), Table 5.3 (3 mm set),
// solver construction, and an independent RK4 integration of the damped
// Hertz contact ODE (docs/theory/contact.md §1.3) for reference values.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "grainflow/dem/dem_solver.hpp"

namespace gf::dem::test {

inline constexpr double kRho = 2500.0;     // kg/m^3
inline constexpr double kE = 2149.4e6;     // Pa
inline constexpr double kNu = 0.3;
inline constexpr double kR = 1.5e-3;       // m
inline constexpr double kPiT = 3.14159265358979323846;

inline double sphere_mass(double r, double rho = kRho) { return rho * 4.0 / 3.0 * kPiT * r * r * r; }

// One type (glass) or two (glass, wall) with the given pair values for every pair.
inline Materials make_materials(double e, double mu_s, double mu_r, int n_types = 1) {
  std::vector<Material> t;
  for (int k = 0; k < n_types; ++k) t.push_back({"m" + std::to_string(k), kRho, kE, kNu});
  std::vector<MaterialPair> p;
  for (int a = 0; a < n_types; ++a)
    for (int b = a; b < n_types; ++b) p.push_back({a, b, e, mu_s, mu_r});
  return Materials(t, p);
}

inline DemConfig make_config(double dt, double e, double mu_s, double mu_r, RollingModel roll = RollingModel::none) {
  DemConfig c;
  c.dt = dt;
  c.gravity = {0.0, 0.0, 0.0};
  c.materials = make_materials(e, mu_s, mu_r);
  c.contact.rolling = roll;
  return c;
}

// Damped Hertz contact ODE for the overlap δ(t) of a binary collision
// (docs/theory/contact.md §1.3): m* δ'' = −k_n(δ) δ − γ_n(δ) δ', with
// k_n = (4/3) E* sqrt(R* δ), γ_n = −2 sqrt(5/6) β_e sqrt(2 E* sqrt(R* δ) m*),
// δ(0) = 0, δ'(0) = v0 (approach speed). Integrated with classical RK4 at a
// step far below the DEM step (h = t_c / 2e5), written independently of the
// engine's kernel. Contact ends when δ returns to 0.
struct OdeResult {
  double duration;      // [s]
  double peak_overlap;  // [m]
  double restitution;   // exit speed / impact speed
};

// m_inertia: the mass that the contact force accelerates (defaults to m*; a
// free sphere against a frozen one with frozen_mass = "real" has m* = m/2 in
// the dashpot but inertia m).
inline OdeResult hertz_ode(double E_eff, double R_eff, double m_eff, double e, double v0, double m_inertia = 0.0) {
  if (m_inertia <= 0.0) m_inertia = m_eff;
  const double l = std::log(e);
  const double beta = l / std::sqrt(l * l + kPiT * kPiT);
  auto acc = [&](double d, double dv) {
    const double dp = d > 0.0 ? d : 0.0;
    const double s = std::sqrt(R_eff * dp);
    const double kn = 4.0 / 3.0 * E_eff * s;
    const double gn = -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2.0 * E_eff * s * m_eff);
    return (-kn * dp - gn * dv) / m_inertia;
  };
  // Hertz duration estimate for the step size.
  const double t_est = 2.87 * std::pow(m_inertia * m_inertia / (R_eff * E_eff * E_eff * v0), 0.2);
  const double h = t_est / 2e5;
  double d = 0.0, dv = v0, t = 0.0, peak = 0.0;
  for (;;) {
    const double k1d = dv, k1v = acc(d, dv);
    const double k2d = dv + 0.5 * h * k1v, k2v = acc(d + 0.5 * h * k1d, dv + 0.5 * h * k1v);
    const double k3d = dv + 0.5 * h * k2v, k3v = acc(d + 0.5 * h * k2d, dv + 0.5 * h * k2v);
    const double k4d = dv + h * k3v, k4v = acc(d + h * k3d, dv + h * k3v);
    const double dn = d + h / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d);
    const double vn = dv + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (dn <= 0.0 && t > 0.0) {
      // Linear interpolation of the crossing inside the last step.
      const double frac = d / (d - dn);
      return {t + frac * h, peak, -(dv + frac * (vn - dv)) / v0};
    }
    d = dn;
    dv = vn;
    t += h;
    peak = std::max(peak, d);
  }
}

}  // namespace gf::dem::test

#include "grainflow/core/rng.hpp"
#include "grainflow/grid/grid.hpp"

namespace gf::dem::test {

// A jittered lattice of n×n×n spheres (radius ±poly polydisperse) with random
// velocities, ids 0.., spacing s, starting at lo.
inline void add_lattice(DemSolver& s, int n, double spacing, const Vec3& lo, double speed, std::uint64_t seed,
                        double r0 = kR, double poly = 0.1) {
  core::Rng rng(seed);
  std::int64_t id = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = r0 * rng.uniform(1.0 - poly, 1.0 + poly);
        const Vec3 x = lo + Vec3{(i + 0.5) * spacing + rng.uniform(-0.05, 0.05) * r0,
                                 (j + 0.5) * spacing + rng.uniform(-0.05, 0.05) * r0,
                                 (k + 0.5) * spacing + rng.uniform(-0.05, 0.05) * r0};
        const Vec3 v{rng.uniform(-speed, speed), rng.uniform(-speed, speed), rng.uniform(-speed, speed)};
        const Vec3 w{rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)};
        s.particles().add(id++, 0, r, sphere_mass(r), x, v, w);
      }
}

inline parallel::Decomposition make_decomp(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic,
                                           std::array<int, 3> blocks, int nranks = 1, int cells = 8) {
  const grid::Grid g = grid::Grid::uniform(lo, hi, {cells, cells, cells});
  return parallel::Decomposition::uniform(g, periodic, blocks, nranks);
}

// Owned particles sorted by id: (id, x, v, omega).
struct Snapshot {
  std::vector<std::int64_t> id;
  std::vector<Vec3> x, v, w;
};
inline Snapshot snapshot(const ParticleStore& p) {
  std::vector<int> order(p.n_local);
  for (int i = 0; i < p.n_local; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p.id[a] < p.id[b]; });
  Snapshot s;
  for (int i : order) {
    s.id.push_back(p.id[i]);
    s.x.push_back(p.x[i]);
    s.v.push_back(p.v[i]);
    s.w.push_back(p.omega[i]);
  }
  return s;
}

}  // namespace gf::dem::test
