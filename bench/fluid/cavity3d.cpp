// grainflow side of the fluid benchmark (`bench/run fluid`):
// 3-D lid-driven cavity, N³ cells, L = 0.1 m, lid U = 1 m/s along x on the
// top (z+) wall, ν = 0.01 m²/s (Re = 10, OpenFOAM's cavity tutorial
// extended to 3-D), from rest, Δt = 0.5 L/(N U). Prints one line per step
// and a summary: time per step including every solver setup, max|∇·u| Δt,
// kinetic energy, memory per cell.
//
// usage: bench_fluid_cavity3d N steps [pressure_tol] [momentum_tol]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "grainflow/cfd/vans_solver.hpp"
#include "grainflow/parallel/comm.hpp"

namespace {

double cpu_s() {  // user + system CPU time of this process [s]
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_utime.tv_sec + 1e-6 * r.ru_utime.tv_usec + r.ru_stime.tv_sec + 1e-6 * r.ru_stime.tv_usec;
}

double rss_mib() {  // resident set size now [MiB]
  std::ifstream f("/proc/self/statm");
  long pages = 0, res = 0;
  f >> pages >> res;
  return res * 4096.0 / (1024.0 * 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  gf::parallel::ensure_mpi_initialized();
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s N steps [pressure_tol] [momentum_tol]\n", argv[0]);
    return 2;
  }
  const int N = std::atoi(argv[1]);
  const int steps = std::atoi(argv[2]);
  const double ptol = argc > 3 ? std::atof(argv[3]) : 1e-8;
  const double mtol = argc > 4 ? std::atof(argv[4]) : 1e-8;
  const double L = 0.1, U = 1.0;
  gf::parallel::Comm comm;
  auto grid = gf::grid::Grid::uniform({0, 0, 0}, {L, L, L}, {N, N, N});
  auto dec = gf::parallel::Decomposition::uniform(grid, {false, false, false}, {1, 1, comm.size()}, comm.size());
  gf::cfd::VansConfig cfg;
  cfg.rho_f = 1.0;
  cfg.nu_f = 0.01;
  cfg.gravity = {0, 0, 0};
  for (auto& b : cfg.bc) b.type = gf::cfd::BcType::wall;
  cfg.bc[5].velocity = {U, 0, 0};
  cfg.dt = 0.5 * L / N / U;
  cfg.pressure_solver.tol = ptol;
  cfg.momentum_solver.tol = mtol;
  cfg.cfl_stop = 2.0;
  cfg.divergence_stop = 1.0;  // the benchmark reports max|∇·u| Δt instead of stopping on it
  // Constant coefficients on a uniform grid: non-Galerkin 7-point coarse
  // operators and skipped relaxation pay here (0.207 vs 0.240 s CPU per step
  // at N = 46); the library default stays Galerkin for the α_f/K_pf jumps.
  cfg.pressure_solver.pfmg_rap_type = cfg.momentum_solver.pfmg_rap_type = 1;
  cfg.pressure_solver.pfmg_skip_relax = cfg.momentum_solver.pfmg_skip_relax = 1;
  // Optional solver variants: GF_BENCH_MOMENTUM_JACOBI=1, GF_BENCH_RAP=0|1, GF_BENCH_SKIP=0|1, GF_BENCH_RELAX=1|2.
  if (const char* e = std::getenv("GF_BENCH_MOMENTUM_JACOBI")) cfg.momentum_solver.jacobi = std::atoi(e) != 0;
  if (const char* e = std::getenv("GF_BENCH_RAP")) cfg.pressure_solver.pfmg_rap_type = cfg.momentum_solver.pfmg_rap_type = std::atoi(e);
  if (const char* e = std::getenv("GF_BENCH_SKIP")) cfg.pressure_solver.pfmg_skip_relax = cfg.momentum_solver.pfmg_skip_relax = std::atoi(e);
  // GF_BENCH_NU overrides ν (e.g. 1e-4, Re = 1000) and GF_BENCH_EXPLICIT sets
  // viscous_explicit_below, to time the explicit-viscous path of CFD-DEM runs.
  if (const char* e = std::getenv("GF_BENCH_NU")) cfg.nu_f = std::atof(e);
  if (const char* e = std::getenv("GF_BENCH_EXPLICIT")) cfg.viscous_explicit_below = std::atof(e);
  if (const char* e = std::getenv("GF_BENCH_RELAX")) cfg.pressure_solver.pfmg_relax_type = cfg.momentum_solver.pfmg_relax_type = std::atoi(e);
  const double rss0 = rss_mib();
  const double cpu0 = cpu_s();
  const auto t_setup0 = std::chrono::steady_clock::now();
  gf::cfd::VansSolver s(dec, comm, cfg);
  const double t_construct =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_setup0).count();
  double total = t_construct;  // construction (hypre grids, halos) counts as setup
  gf::cfd::StepReport rep;
  for (int k = 0; k < steps; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    rep = s.step();
    const double dt_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    total += dt_wall;
    if (comm.rank() == 0)
      std::printf("step %3d  wall %.4f s (momentum solves %.4f, pressure solve %.4f)  p_iter %2d  m_iter %3d  setup %d  "
                  "div*dt %.3e  KE %.8e J\n",
                  k + 1, dt_wall, rep.wall_momentum_solve, rep.wall_pressure_solve, rep.pressure_iterations,
                  rep.momentum_iterations, int(rep.pressure_setup), rep.continuity, s.kinetic_energy());
  }
  const double cells = double(N) * N * N;
  const double ke = s.kinetic_energy();
  const double div = s.max_continuity_error() * cfg.dt;
  const double mem = comm.sum(rss_mib() - rss0);
  if (comm.rank() == 0) {
    std::printf("RESULT grainflow cavity3d N=%d cells=%.0f steps=%d ranks=%d dt=%.6g s\n", N, cells, steps, comm.size(),
                cfg.dt);
    std::printf("RESULT time_per_step_s=%.5f cpu_per_step_s=%.5f (incl. construction %.4f s and all setups)\n",
                total / steps, (cpu_s() - cpu0) / steps, t_construct);
    std::printf("RESULT max_div_dt=%.3e kinetic_energy_J=%.10e memory_per_cell_bytes=%.0f\n", div, ke,
                mem * 1024.0 * 1024.0 / cells);
  }
  return 0;
}
