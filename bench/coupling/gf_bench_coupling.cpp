// bench/run coupling — cost of the CFD-DEM coupling stages per particle and coupling interval.
// Case: the settled 18,500-sphere column of bench/run dem (tests/data/bench/dem_packing_3mm.csv, 3 mm glass,
// box 93 x 30 mm, y periodic, walls at x = 0, 93 mm and a floor), in water with an upward inflow of 5 mm/s
// (below minimum fluidisation, the bed stays put): divided void fraction, Di Felice drag, Model B, modified
// pressure + Archimedes, implicit exchange, coupling interval 50 (Δt_DEM = 1e-6 s, Δt_c = 5e-5 s), fluid cells
// 6.2 x 6 x 6.25 mm (V_cell/V_p = 16). Timed by the coupler's stage clocks (CfdDemCoupler::timings),
// one thread; the headline uses the thread CPU clock (the machine may be shared), wall time is printed too.
// Stages: void fraction, interpolation, forces, exchange (K_pf/f_exp and the implicit response); smoothing
// (l = 3 d) is timed in a second run and reported apart; the fluid step is reported, not counted.
// Last line: coupling: <µs> us/particle/interval, overhead <coupling stages / DEM time of the interval>.
// Usage: gf_bench_coupling PACKING.csv [--warmup N] [--intervals N] [--smoothing-intervals N]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../bench_packing.hpp"
#include "grainflow/coupling/cfd_dem_coupler.hpp"
#include "grainflow/parallel/comm.hpp"

using gf::core::Vec3;

namespace {

constexpr double kLX = 0.093, kLY = 0.030, kLZ = 0.2, kRho = 2500.0, kPi = 3.14159265358979323846;

struct Packing {
  std::vector<Vec3> x;
  std::vector<double> r;
};

Packing read_packing(const std::string& path) {
  const gf::bench::SphereRows rows = gf::bench::read_packing_csv(path);
  Packing pk;
  for (std::size_t i = 0; i < rows.x.size(); ++i) {
    pk.x.push_back({rows.x[i], std::fmod(rows.y[i] + kLY, kLY), rows.z[i]});
    pk.r.push_back(rows.r[i]);
  }
  return pk;
}

gf::coupling::CouplingTimings run(const Packing& pk, double smoothing, int warmup, int intervals) {
  using namespace gf;
  parallel::Comm comm;
  dem::DemConfig cfg;
  cfg.dt = 1e-6;
  cfg.gravity = {0.0, 0.0, -9.81};
  cfg.skin = 0.75e-3;
  cfg.materials = dem::Materials({{"glass", kRho, 2149.4e6, 0.3}, {"wall", kRho, 2149.4e6, 0.3}},
                                 {{0, 0, 0.98, 0.48, 0.005}, {0, 1, 0.98, 0.48, 0.005}, {1, 1, 0.98, 0.48, 0.005}});
  const auto grid = grid::Grid::uniform({0, 0, 0}, {kLX, kLY, kLZ}, {15, 5, 32});
  const auto decomp = parallel::Decomposition::uniform(grid, {false, true, false}, {1, 1, 1}, 1);
  dem::DemSolver dem(cfg, decomp, comm);
  dem.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
  dem.add_plane_wall({0, 0, 0}, {1, 0, 0}, 1);
  dem.add_plane_wall({kLX, 0, 0}, {-1, 0, 0}, 1);
  auto& p = dem.particles();
  p.reserve(static_cast<int>(pk.x.size()));
  for (std::size_t i = 0; i < pk.x.size(); ++i)
    p.add(static_cast<std::int64_t>(i), 0, pk.r[i], kRho * 4.0 / 3.0 * kPi * pk.r[i] * pk.r[i] * pk.r[i], pk.x[i], {},
          {});
  dem.setup();
  const int N = 50;
  cfd::VansConfig fc;
  fc.rho_f = 1000.0;
  fc.nu_f = 1e-6;
  fc.model = cfd::VansModel::B;
  fc.pressure = cfd::PressureForm::modified;
  fc.gravity = cfg.gravity;
  fc.bc[0].type = fc.bc[1].type = cfd::BcType::wall;
  fc.bc[2].type = fc.bc[3].type = cfd::BcType::periodic;
  fc.bc[4].type = cfd::BcType::inlet;
  fc.bc[4].velocity = {0, 0, 5e-3};
  fc.bc[5].type = cfd::BcType::outlet;
  fc.dt = N * cfg.dt;
  fc.viscous_explicit_below = 0.1;
  fc.pressure_solver.tol = 1e-8;  // the bed makes the pressure operator stiff (K_pf inside its coefficient)
  fc.pressure_solver.max_iter = 200;
  cfd::VansSolver fluid(decomp, comm, fc);
  coupling::CouplerConfig cc;
  cc.drag = coupling::drag::DragLaw::di_felice;
  cc.forces = coupling::make_force_set(cfd::VansModel::B, cfd::PressureForm::modified, {"drag", "buoyancy"}, true, false);
  cc.fluid = {fc.rho_f, fc.rho_f * fc.nu_f, fc.gravity};
  cc.deposition = {coupling::VoidFractionModel::divided, 0.0, 1.5e-3};
  cc.coupling_interval = N;
  cc.scheme = coupling::CouplingScheme::implicit;
  cc.smoothing_length = smoothing;
  coupling::CfdDemCoupler cp(cc, decomp, comm, dem, &fluid);
  for (int k = 0; k < warmup; ++k) cp.step();
  cp.reset_timings();
  for (int k = 0; k < intervals; ++k) cp.step();
  return cp.timings();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PACKING.csv [--warmup N] [--intervals N] [--smoothing-intervals N]\n", argv[0]);
    return 2;
  }
  int warmup = 2, intervals = 10, sm_intervals = 4;
  for (int a = 2; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--warmup") warmup = std::atoi(argv[a + 1]);
    else if (k == "--intervals") intervals = std::atoi(argv[a + 1]);
    else if (k == "--smoothing-intervals") sm_intervals = std::atoi(argv[a + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  gf::parallel::ensure_mpi_initialized();
  const Packing pk = read_packing(argv[1]);
  const double n = double(pk.x.size());
  std::printf("gf_bench_coupling: %zu particles, divided, di_felice, Model B, implicit, coupling interval 50, "
              "15 x 5 x 32 cells; %d warm-up + %d timed intervals\n", pk.x.size(), warmup, intervals);
  const auto tt = run(pk, 0.0, warmup, intervals);
  const double per = 1e6 / (n * double(tt.intervals));  // s → µs per particle per interval
  auto stages = [](const gf::coupling::StageTimes& t) { return t.void_fraction + t.interpolation + t.forces + t.exchange; };
  std::printf("  stage            thread CPU    wall   [us/particle/interval]\n");
  auto row = [&](const char* name, double gf::coupling::StageTimes::*m, const char* note) {
    std::printf("  %-15s %9.3f %9.3f %s\n", name, tt.cpu.*m * per, tt.wall.*m * per, note);
  };
  row("void fraction", &gf::coupling::StageTimes::void_fraction, "");
  row("interpolation", &gf::coupling::StageTimes::interpolation, "");
  row("forces", &gf::coupling::StageTimes::forces, "");
  row("exchange", &gf::coupling::StageTimes::exchange, "");
  row("(fluid step)", &gf::coupling::StageTimes::fluid, "not counted");
  row("(DEM, 50 steps)", &gf::coupling::StageTimes::dem, "");
  std::printf("  total coupling  %9.3f %9.3f\n", stages(tt.cpu) * per, stages(tt.wall) * per);
  if (sm_intervals > 0) {
    const auto s = run(pk, 3 * 3e-3, warmup, sm_intervals);
    const double ps = 1e6 / (n * double(s.intervals));
    std::printf("  smoothing (l = 3 d, %d intervals) %.3f (CPU) %.3f (wall) us/particle/interval, apart\n", sm_intervals,
                s.cpu.smoothing * ps, s.wall.smoothing * ps);
  }
  std::printf("coupling: %.4g us/particle/interval, overhead %.4g\n", stages(tt.cpu) * per, stages(tt.cpu) / tt.cpu.dem);
  return 0;
}
