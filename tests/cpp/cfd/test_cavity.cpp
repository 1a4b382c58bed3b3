// Lid-driven cavity against Ghia, Ghia & Shin (1982), "High-Re solutions for
// incompressible flow using the Navier–Stokes equations and a multigrid
// method", J. Comput. Phys. 48, 387–411, Tables I and II (u on the vertical
// and v on the horizontal centreline).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "cfd_test_util.hpp"

namespace gf::cfd {
namespace {

struct GhiaPoint {
  double s, re100, re1000;
};
// Table I: u(x = 0.5, y); s = y.
const GhiaPoint kGhiaU[] = {
    {1.0000, 1.00000, 1.00000},   {0.9766, 0.84123, 0.65928},   {0.9688, 0.78871, 0.57492},
    {0.9609, 0.73722, 0.51117},   {0.9531, 0.68717, 0.46604},   {0.8516, 0.23151, 0.33304},
    {0.7344, 0.00332, 0.18719},   {0.6172, -0.13641, 0.05702},  {0.5000, -0.20581, -0.06080},
    {0.4531, -0.21090, -0.10648}, {0.2813, -0.15662, -0.27805}, {0.1719, -0.10150, -0.38289},
    {0.1016, -0.06434, -0.29730}, {0.0703, -0.04775, -0.22220}, {0.0625, -0.04192, -0.20196},
    {0.0547, -0.03717, -0.18109}, {0.0000, 0.00000, 0.00000}};
// Table II: v(x, y = 0.5); s = x.
const GhiaPoint kGhiaV[] = {
    {1.0000, 0.00000, 0.00000},   {0.9688, -0.05906, -0.21388}, {0.9609, -0.07391, -0.27669},
    {0.9531, -0.08864, -0.33714}, {0.9453, -0.10313, -0.39188}, {0.9063, -0.16914, -0.51550},
    {0.8594, -0.22445, -0.42665}, {0.8047, -0.24533, -0.31966}, {0.5000, 0.05454, 0.02526},
    {0.2344, 0.17527, 0.32235},   {0.2266, 0.17507, 0.33075},   {0.1563, 0.16077, 0.37095},
    {0.0938, 0.12317, 0.32627},   {0.0781, 0.10890, 0.30353},   {0.0703, 0.10091, 0.29012},
    {0.0625, 0.09233, 0.27485},   {0.0000, 0.00000, 0.00000}};

// Linear interpolation of samples (x_k, f_k) at x, with end values at the walls.
double interp(const std::vector<double>& xs, const std::vector<double>& fs, double x) {
  if (x <= xs.front()) return fs.front();
  if (x >= xs.back()) return fs.back();
  std::size_t k = 1;
  while (xs[k] < x) ++k;
  const double t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
  return (1 - t) * fs[k - 1] + t * fs[k];
}

// Max centreline deviation from Ghia in units of the lid speed.
double cavity_deviation(int n, double Re, double dt, int max_steps, bool high_re) {
  testing::Case c;
  c.grid = grid::Grid::uniform({0, 0, 0}, {1, 1, 1.0 / n}, {n, n, 1});
  for (int s = 0; s < 4; ++s) c.cfg.bc[s].type = BcType::wall;
  c.cfg.bc[3].velocity = {1.0, 0.0, 0.0};
  c.cfg.bc[4].type = BcType::slip;
  c.cfg.bc[5].type = BcType::slip;
  c.cfg.rho_f = 1.0;
  c.cfg.nu_f = 1.0 / Re;
  c.cfg.gravity = {0, 0, 0};
  c.cfg.dt = dt;
  c.cfg.pressure_solver.tol = 1e-8;
  c.cfg.momentum_solver.tol = 1e-10;
  auto s = testing::make_solver(c);
  // March to steady state: stop when the largest velocity change per unit time
  // is below 1e-4 U²/L; with the slowest decay time of a few L/U the centreline
  // values are then within ~5e-4 U of steady, far inside the 2 % tolerance.
  std::vector<double> prev(s->u(0).storage(0));
  for (int k = 1; k <= max_steps; ++k) {
    s->step();
    if (k % 50 == 0) {
      double ch = 0.0;
      const auto& cur = s->u(0).storage(0);
      for (std::size_t q = 0; q < cur.size(); ++q) ch = std::max(ch, std::abs(cur[q] - prev[q]));
      prev = cur;
      if (ch / (50 * dt) < 1e-4) break;
    }
  }
  const auto u = s->u(0).view(0), v = s->u(1).view(0);
  std::vector<double> ys{0.0}, us{0.0}, xs{0.0}, vs{0.0};
  for (int j = 0; j < n; ++j) {
    ys.push_back(s->grid().centre(1, j));
    us.push_back(u(n / 2, j, 0));  // x-face n/2 lies on x = 0.5
    xs.push_back(s->grid().centre(0, j));
    vs.push_back(v(j, n / 2, 0));
  }
  ys.push_back(1.0);
  us.push_back(1.0);
  xs.push_back(1.0);
  vs.push_back(0.0);
  double dev = 0.0;
  for (const auto& g : kGhiaU) dev = std::max(dev, std::abs(interp(ys, us, g.s) - (high_re ? g.re1000 : g.re100)));
  for (const auto& g : kGhiaV) dev = std::max(dev, std::abs(interp(xs, vs, g.s) - (high_re ? g.re1000 : g.re100)));
  std::printf("cavity Re %.0f on %d^2: max deviation from Ghia %.4f U after t = %.2f s\n", Re, n, dev, s->time());
  return dev;
}

TEST(Cavity, GhiaRe100On64) {
  // Tolerance: 2 % of U at Re = 100 on 64² (Ghia's 129² multigrid
  // solution is grid-converged to well below that).
  EXPECT_LT(cavity_deviation(64, 100.0, 0.01, 6000, false), 0.02);
}

// Slow tier (about 2 to 12 minutes here): runs only with GF_SLOW=1 (make test-slow).
TEST(Cavity, SLOW_GhiaRe1000On128) {
  if (std::getenv("GF_SLOW") == nullptr) GTEST_SKIP() << "slow tier: set GF_SLOW=1 (make test-slow)";
  EXPECT_LT(cavity_deviation(128, 1000.0, 0.005, 20000, true), 0.03);
}

}  // namespace
}  // namespace gf::cfd
