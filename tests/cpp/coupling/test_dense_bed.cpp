// Dense checks (docs/theory/README.md §0.4 items 7 and 9): a laterally periodic fixed random bed of 3 mm glass
// spheres (n ≈ 0.45) with upward flow through the whole coupled chain (void fraction, trilinear interpolation,
// Ergun drag, implicit exchange, VANS solver), and the void-fraction volume balance of a dense bed.
// Bed: a window x ∈ [30, 60] mm (10 d), y ∈ [0, 30] mm (periodic, 10 d), centres z ∈ [30, 90] mm (20 d) of the
// LIGGGHTS-settled column tests/data/bench/dem_packing_3mm.csv (bench/dem/liggghts/make_packing.sh), ≥ 10 d from
// its side walls; spheres that would overlap a periodic image across the new x seam are dropped. Frozen.
// Fluid: inlet U (superficial) at z = 12 mm, outlet p = 0 at the top (≈ 108 mm); cells 15 × 15 × 6 mm
// (V_cell/V_p = 96). Reference: Ergun (1952), −dp/dz = 150 (1−n)² μ U/(n³ d²) + 1.75 (1−n) ρ U²/(n³ d) (spec
// drag.md §5.4), n the mean α_f of the measuring layers (cells ≥ d + h/2 (+ 2 b) inside either bed face), −dp/dz the
// least-squares slope of the laterally averaged pressure there. Tolerance 2 % (docs/theory/README.md §0.4 item 7; the targets
// 5 %): the law is evaluated per particle with its own interpolated α_f, so the bed's vertical porosity
// layering (0.44–0.48 per 6 mm layer) and interpolation shift the mean drag by < 1 % (measured −0.6 to −0.8 %).
// Finer lateral cells resolve the porosity scatter between cell columns, the flow takes the more open ones and
// the pressure drop falls: −1.8 % at 10 mm, −4.5 % at 6 mm (Re_p 30); that case is printed, not asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "coupling_test_util.hpp"
#include "grainflow/coupling/cfd_dem_coupler.hpp"

using namespace gf;
using namespace gf::coupling;
using namespace gf::coupling::test;

namespace {

constexpr double kD = 3e-3;                        // sphere diameter of the packing [m]
constexpr double kX0 = 0.030, kX1 = 0.060;         // window in x [m] (made periodic)
constexpr double kY1 = 0.030;                      // the packing's periodic y period [m]
constexpr double kZ0 = 0.030, kZ1 = 0.090;         // centres of the bed [m]
constexpr double kZlo = 0.012, kZhi = 0.108;  // fluid column (the top rounded up to whole cells) [m]
constexpr double kH = 0.006;                  // vertical cell size [m]

std::vector<core::Vec3> load_bed() {
  std::ifstream in(std::string(GF_TEST_DATA_DIR) + "/bench/dem_packing_3mm.csv");
  std::string line;
  std::getline(in, line);  // header x,y,z,r
  std::vector<core::Vec3> all;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double v[4];
    char c;
    s >> v[0] >> c >> v[1] >> c >> v[2] >> c >> v[3];
    if (v[0] >= kX0 && v[0] < kX1 && v[2] >= kZ0 && v[2] < kZ1) all.push_back({v[0], v[1], v[2]});
  }
  // The x seam is new: drop a sphere that overlaps another's periodic image (y is periodic in the packing).
  std::vector<core::Vec3> bed;
  const double L = kX1 - kX0;
  for (const auto& x : all) {
    bool clash = false;
    for (const auto& q : bed) {
      core::Vec3 dx = x - q;
      dx.x -= L * std::round(dx.x / L);
      dx.y -= kY1 * std::round(dx.y / kY1);
      if (core::norm(dx) < kD * (1.0 - 1e-3) && std::abs(x.x - q.x) > 0.5 * L) clash = true;
    }
    if (!clash) bed.push_back(x);
  }
  return bed;
}

struct BedResult {
  double dpdz = 0.0, ergun = 0.0, n = 0.0;  // measured −dp/dz, Ergun's [Pa/m], window porosity [-]
  double V_alpha = 0.0, V_p = 0.0;          // Σ (1 − α_f) V_c and Σ V_p [m^3]
  std::int64_t clipped = 0;
  int steps = 0;
};

// nx: cells across the 30 mm period (lateral cell 30/nx mm); vfm, bandwidth: void-fraction model.
BedResult run_bed(const std::vector<core::Vec3>& bed, double U, cfd::VansModel model, int nx, VoidFractionModel vfm,
                  double bandwidth) {
  parallel::Comm comm;
  const int nz = int(std::ceil((kZhi - kZlo) / kH - 1e-9));
  const auto g = grid::Grid::uniform({kX0, 0, kZlo}, {kX1, kY1, kZlo + nz * kH}, {nx, nx, nz});
  const auto dc = parallel::Decomposition::uniform(g, {true, true, false}, {1, 1, 1}, 1);
  dem::DemConfig dcfg;
  dcfg.dt = 1e-3;
  dcfg.gravity = {0, 0, 0};
  dcfg.materials = dem::Materials({{"glass", kRhoP, 2149.4e6, 0.3}}, {{0, 0, 0.9, 0.3, 0.0}});
  dcfg.allow_large_dt = true;  // frozen spheres without contacts: nothing is integrated
  dem::DemSolver dem(dcfg, dc, comm);
  const double r = kD / 2, m = kRhoP * sphere_volume(kD);
  for (std::size_t i = 0; i < bed.size(); ++i)
    dem.particles().add(std::int64_t(i), 0, r, m, bed[i], {}, {}, dem::kFrozen | dem::kNoContacts);
  dem.setup();
  cfd::VansConfig fc = inflow_column_config(model, U);
  fc.dt = dcfg.dt;
  cfd::VansSolver fluid(dc, comm, fc);
  CouplerConfig cfg;
  cfg.drag = drag::DragLaw::ergun;
  const std::vector<std::string> names =
      model == cfd::VansModel::A ? std::vector<std::string>{"drag", "pressure_gradient", "viscous", "buoyancy"}
                                 : std::vector<std::string>{"drag", "buoyancy"};
  cfg.forces = make_force_set(model, cfd::PressureForm::modified, names, true, false);
  cfg.fluid = {kRhoF, kMu, {0, 0, 0}};
  cfg.deposition = {vfm, bandwidth, r};
  cfg.coupling_interval = 1;
  cfg.scheme = CouplingScheme::implicit;
  CfdDemCoupler cp(cfg, dc, comm, dem, &fluid);
  BedResult res;
  grid::BlockField<double> p(dc.local_boxes(0), 1, 1, 0.0);
  // Layers clear of the bed faces (28.5 and 91.5 mm): the whole cell at least d inside, plus 2 b for the kernel.
  std::vector<int> layers;
  const double margin = 0.5 * kH + kD + 2.0 * bandwidth;
  for (int k = 0; k < nz; ++k) {
    const double z = g.centre(2, k);
    if (z > kZ0 - r + margin && z < kZ1 + r - margin) layers.push_back(k);
  }
  auto slope = [&] {
    fluid.pressure(p);
    const auto pv = p.view(0);
    double sz = 0, sp = 0, szz = 0, szp = 0;
    for (int k : layers) {
      double pm = 0.0;
      for (int j = 0; j < nx; ++j)
        for (int i = 0; i < nx; ++i) pm += pv(i, j, k) / (nx * nx);
      const double z = g.centre(2, k);
      sz += z;
      sp += pm;
      szz += z * z;
      szp += z * pm;
    }
    const double nl = double(layers.size());
    return -(nl * szp - sz * sp) / (nl * szz - sz * sz);
  };
  double last = 0.0;
  for (int k = 0; k < 400; ++k) {
    const auto rep = cp.step();
    res.clipped = rep.void_fraction.clipped_cells;
    const double s = slope();
    res.steps = k + 1;
    if (k > 20 && std::abs(s - last) < 1e-6 * std::abs(s)) break;  // steady
    last = s;
  }
  res.dpdz = last;
  const auto a = cp.alpha_f().view(0);
  double sum_a = 0.0;
  int cnt = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i) {
        res.V_alpha += (1.0 - a(i, j, k)) * g.cell_volume(i, j, k);
        if (std::find(layers.begin(), layers.end(), k) != layers.end()) {
          sum_a += a(i, j, k);
          ++cnt;
        }
      }
  res.V_p = double(bed.size()) * sphere_volume(kD);
  res.n = sum_a / cnt;
  const double n = res.n, ap = 1.0 - n;
  res.ergun = 150.0 * ap * ap * kMu * U / (n * n * n * kD * kD) + 1.75 * ap * kRhoF * U * U / (n * n * n * kD);  // Eq. 2.21
  return res;
}

}  // namespace

TEST(DenseBed, PressureDropMatchesErgun) {
  const auto bed = load_bed();
  ASSERT_GE(bed.size(), 2000u);
  struct Case {
    double U;  // superficial velocity [m/s]
    cfd::VansModel model;
    int nx;    // cells across the 30 mm period
    VoidFractionModel vf;
    double b;  // kernel bandwidth [m]
    bool gated;
  };
  const auto dv = VoidFractionModel::divided, df = VoidFractionModel::diffusion;
  const Case cases[] = {{1e-3, cfd::VansModel::B, 2, dv, 0.0, true},    {1e-2, cfd::VansModel::B, 2, dv, 0.0, true},
                        {5e-2, cfd::VansModel::B, 2, dv, 0.0, true},    {1e-2, cfd::VansModel::A, 2, dv, 0.0, true},
                        {1e-2, cfd::VansModel::B, 2, df, 2 * kD, true}, {1e-2, cfd::VansModel::B, 5, dv, 0.0, false}};
  for (const Case& c : cases) {
    const BedResult r = run_bed(bed, c.U, c.model, c.nx, c.vf, c.b);
    const double h = (kX1 - kX0) / c.nx;
    std::printf("  bed of %zu spheres, model %c, %s, cells %.0f x %.0f x %.0f mm, U = %.3g m/s (Re_p %.0f): n = %.4f, "
                "-dp/dz = %.6g Pa/m, Ergun %.6g, rel %+.2e (%d steps)%s; sum(1-a)V/sum V_p - 1 = %.1e\n",
                bed.size(), c.model == cfd::VansModel::A ? 'A' : 'B', c.vf == dv ? "divided" : "diffusion b = 2d",
                1e3 * h, 1e3 * h, 1e3 * kH, c.U, kRhoF * c.U * kD / kMu, r.n, r.dpdz, r.ergun, r.dpdz / r.ergun - 1.0,
                r.steps, c.gated ? "" : " [reported]", r.V_alpha / r.V_p - 1.0);
    if (c.gated) {
      EXPECT_NEAR(r.dpdz / r.ergun, 1.0, 0.02);
    }
    EXPECT_GT(r.n, 0.40);
    EXPECT_LT(r.n, 0.48);
    // Σ (1 − α_f) V_c = Σ V_p in a dense bed, nothing clipped (docs/theory/void_fraction.md §4.1, docs/theory/README.md §0.4 item 9). int64 deposition rounds
    // each particle's volume once to 2^-41 V_cell (deposition.hpp), the same way for equal spheres, so the
    // bound is n_p 2^-41 V_cell, plus 1e-15 for the double sum.
    EXPECT_EQ(r.clipped, 0);
    EXPECT_NEAR(r.V_alpha, r.V_p, double(bed.size()) * std::ldexp(h * h * kH, -41) + 1e-15 * r.V_p);
  }
}
