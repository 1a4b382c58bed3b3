// Impulse balance of the two-way coupling (docs/theory/exchange.md §7.4): in a closed box without gravity the
// impulse the particles receive from the exchanged forces equals minus the impulse the fluid's exchange term
// takes, interval by interval, to round-off. A closed box is the hard case: its wall faces are not solved, so
// a cell next to a wall passes on only half of a cell source unless the coupler scales it (φ, FluidExchangeMap),
// and the implicit term −K_pf u^{n+1} differs from the −K_p(u^n − v) the particles were given unless the
// coupler hands them the fluid's response (Û^{n+1} − Û^n).
//  - Particle side: Σ m_i Δv_i from the DEM state, minus the non-exchanged forces (pressure gradient, viscous)
//    times Δt_c; no gravity and no contacts (the spheres stay apart and away from the walls).
//  - Fluid side: recomputed here face by face from the solver's state after each step, with its documented
//    discretisation (vans_solver.hpp, vans_step.cpp k_face): Σ_F V_F Δt (−K_F u_F^{n+1} + ½(f_P + f_W)) over
//    the faces the momentum equation solves; K_F = aF²·½(K_P/α_P² + K_W/α_W²) (Model A) or aF·½(K_P/α_P + K_W/α_W).
//  - Virtual mass (two variants): the particles' fluid force includes the implicit −m_add dv/dt, whose reaction
//    the fluid gets one interval late; the last interval's m_add (v − v_couple) is the pending lag.
// Tolerance: 1e-9 of the cumulative |impulse|. The exchange goes through int64 fixed point (deposition.hpp,
// resolution ~1e-12 of a unit per cell and value) and double sums over ~10^3 cells and 120 intervals; anything
// not round-off (a lost wall share, the implicit lag) is 1e-3 to 1e-1 of it (printed as "without the fix").
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "coupling_test_util.hpp"
#include "grainflow/core/rng.hpp"
#include "grainflow/coupling/cfd_dem_coupler.hpp"

using namespace gf;
using namespace gf::coupling;
using namespace gf::coupling::test;

namespace {

struct Variant {
  cfd::VansModel model;
  CouplingScheme scheme;
  VoidFractionModel vf;
  double smoothing_d;  // smoothing length in diameters (0 = off)
  bool periodic_x;     // x periodic, y and z walls (else all six sides walls)
  std::array<int, 3> blocks{1, 1, 1};  // blocks of the one rank (faces and ghosts across block edges)
  bool virtual_mass = false;           // c_VM = 0.5: the fluid gets the added mass's reaction one interval late
};

// Σ over solved faces of V_F (−K_F u_F + ½ (f_P + f_W)) [N]: the exchange force the fluid applied in its last
// step, recomputed from its fields (every block's cells' low faces: interior faces of a box with walls, or
// periodic x, where the face at i = 0 reads the image cell in the ghost layer).
core::Vec3 fluid_exchange_force(cfd::VansSolver& fl, bool periodic_x) {
  const auto& g = fl.grid();
  const bool model_a = fl.config().model == cfd::VansModel::A;
  core::Vec3 S{};
  for (int b = 0; b < fl.num_blocks(); ++b) {
  const auto a = fl.alpha_f().view(b), K = fl.K_pf().view(b), f = fl.f_exp().view(b);
  const auto& bx = fl.box(b);
  for (int d = 0; d < 3; ++d) {
    const auto u = fl.u(d).view(b);
    const bool per = d == 0 && periodic_x;
    for (int k = bx.lo[2]; k < bx.hi[2]; ++k)
      for (int j = bx.lo[1]; j < bx.hi[1]; ++j)
        for (int i = bx.lo[0]; i < bx.hi[0]; ++i) {
          const int q[3] = {i, j, k};
          if (!per && q[d] == 0) continue;  // wall face: velocity fixed, not solved
          int w[3] = {i, j, k};
          w[d] -= 1;  // periodic: the ghost cell holds the image (halo-filled)
          const double aP = a(i, j, k), aW = a(w[0], w[1], w[2]), aF = 0.5 * (aP + aW);
          const double KP = K(i, j, k), KW = K(w[0], w[1], w[2]);
          const double KF = model_a ? aF * aF * 0.5 * (KP / (aP * aP) + KW / (aW * aW)) : aF * 0.5 * (KP / aP + KW / aW);
          const double fF = 0.5 * (f(i, j, k, d) + f(w[0], w[1], w[2], d));
          const double wP = g.width(d, q[d]), wW = g.width(d, per && q[d] == 0 ? g.n(d) - 1 : q[d] - 1);
          double V = 0.5 * (wP + wW);
          for (int t = 0; t < 3; ++t)
            if (t != d) V *= g.width(t, q[t]);
          S[d] += V * (-KF * u(i, j, k) + fF);
        }
  }
  }
  return S;
}

struct Result {
  double worst_rel = 0.0;  // max over intervals |P_particles + J_fluid| / Σ|J|
  double J_abs = 0.0;      // Σ_intervals |J_fluid| [N s]
  double P_end = 0.0;      // |particle momentum change| at the end [kg m/s]
  double P_scale = 0.0;    // Σ m_i |v_i(0)| [kg m/s]
  double worst_unlagged = 0.0;  // virtual mass: the same without the pending last-interval reaction
};

Result run(const Variant& var) {
  parallel::Comm comm;
  const double d = 1e-3, Vp = sphere_volume(d), h = std::cbrt(8.0 * Vp);  // V_cell/V_p = 8
  const int n = 10;
  const auto g = grid::Grid::uniform({0, 0, 0}, {n * h, n * h, n * h}, {n, n, n});
  const auto dc = parallel::Decomposition::uniform(g, {var.periodic_x, false, false}, var.blocks, 1);
  dem::DemConfig dcfg;
  dcfg.dt = 2e-5;
  dcfg.gravity = {0, 0, 0};
  dcfg.materials = dem::Materials({{"glass", kRhoP, 2149.4e6, 0.3}}, {{0, 0, 0.9, 0.3, 0.0}});
  dcfg.allow_large_dt = true;  // no contacts: the spheres stay apart
  const double c_vm = 0.5;
  if (var.virtual_mass) dcfg.added_mass_density = c_vm * kRhoF;
  dem::DemSolver dem(dcfg, dc, comm);
  // Spheres on a coarse lattice (no contacts), some in the cells next to the walls, random velocities.
  core::Rng rng(7);
  int id = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 2; ++c) {
        const double r = 0.5 * d * rng.uniform(0.7, 1.0);
        const core::Vec3 x{(0.75 + 4.0 * a + rng.uniform(-0.1, 0.1)) * h, (0.7 + 4.2 * b + rng.uniform(-0.1, 0.1)) * h,
                           (1.5 + 6.8 * c + rng.uniform(-0.3, 0.3)) * h};
        // ≤ 8 mm/s: a sphere travels < 0.5 mm in the 0.06 s run, so none reaches a wall.
        const core::Vec3 v{rng.uniform(-8e-3, 8e-3), rng.uniform(-8e-3, 8e-3), rng.uniform(-8e-3, 8e-3)};
        dem.particles().add(id++, 0, r, kRhoP * sphere_volume(2 * r), x, v, {});
      }
  dem.setup();
  cfd::VansConfig fc = water_config(var.model, cfd::BcType::wall);
  if (var.periodic_x) fc.bc[0].type = fc.bc[1].type = cfd::BcType::periodic;
  const int N = 25;
  fc.dt = N * dcfg.dt;
  cfd::VansSolver fluid(dc, comm, fc);
  CouplerConfig cfg;
  cfg.drag = drag::DragLaw::di_felice;
  std::vector<std::string> names =
      var.model == cfd::VansModel::A ? std::vector<std::string>{"drag", "pressure_gradient", "viscous", "buoyancy"}
                                     : std::vector<std::string>{"drag", "buoyancy"};
  if (var.virtual_mass) names.push_back("virtual_mass");
  cfg.forces = make_force_set(var.model, cfd::PressureForm::modified, names, true, false);
  cfg.forces.c_vm = c_vm;
  cfg.fluid = {kRhoF, kMu, {0, 0, 0}};
  cfg.deposition = {var.vf, var.vf == VoidFractionModel::diffusion ? 2.0 * d : 0.0, d / 2};
  cfg.smoothing_length = var.smoothing_d * d;
  cfg.coupling_interval = N;
  cfg.scheme = var.scheme;
  CfdDemCoupler cp(cfg, dc, comm, dem, &fluid);
  const auto& p = dem.particles();
  auto momentum = [&] {
    core::Vec3 P{};
    for (int i = 0; i < p.n_local; ++i) P += p.mass[i] * p.v[i];
    return P;
  };
  const core::Vec3 P0 = momentum();
  const double dt_c = cp.interval();
  core::Vec3 J{}, local{};  // fluid exchange impulse; impulse of the non-exchanged particle forces
  Result res;
  for (int i = 0; i < p.n_local; ++i) res.P_scale += p.mass[i] * core::norm(p.v[i]);
  for (int k = 0; k < 120; ++k) {
    cp.step();
    const core::Vec3 S = fluid_exchange_force(fluid, var.periodic_x);
    J += dt_c * S;
    res.J_abs += dt_c * core::norm(S);
    for (int i = 0; i < p.n_local; ++i) local += dt_c * cp.forces().F_local[i];
    // With virtual mass the particle's fluid force includes the implicit −m_add dv/dt (integrated by the DEM as
    // added mass), so m Δv less the local forces is still the particles' fluid impulse; the fluid has the added
    // mass's reaction up to the interval before the last, the last one, m_add (v − v_couple), is pending (one
    // interval of lag). m_add = c_VM ρ_f V_p as the DEM integrates it.
    core::Vec3 pending{};
    if (var.virtual_mass)
      for (int i = 0; i < p.n_local; ++i)
        pending += c_vm * kRhoF * sphere_volume(2 * p.radius[i]) * (p.v[i] - p.v_couple[i]);
    const core::Vec3 dP = momentum() - P0 - local;
    res.worst_rel = std::max(res.worst_rel, core::norm(dP + J + pending) / res.J_abs);
    res.worst_unlagged = std::max(res.worst_unlagged, core::norm(dP + J) / res.J_abs);
    res.P_end = core::norm(dP);
  }
  return res;
}

}  // namespace

TEST(ImpulseBalance, ClosedBoxToRoundOff) {
  const Variant variants[] = {
      {cfd::VansModel::B, CouplingScheme::implicit, VoidFractionModel::divided, 0.0, false},
      {cfd::VansModel::B, CouplingScheme::explicit_, VoidFractionModel::divided, 0.0, false},
      {cfd::VansModel::A, CouplingScheme::implicit, VoidFractionModel::divided, 0.0, false},
      {cfd::VansModel::A, CouplingScheme::implicit, VoidFractionModel::diffusion, 0.0, false},
      {cfd::VansModel::B, CouplingScheme::implicit, VoidFractionModel::trilinear, 2.0, false},
      {cfd::VansModel::B, CouplingScheme::implicit, VoidFractionModel::divided, 0.0, true},
      {cfd::VansModel::A, CouplingScheme::implicit, VoidFractionModel::trilinear, 1.0, true, {2, 1, 2}},
      {cfd::VansModel::A, CouplingScheme::implicit, VoidFractionModel::diffusion, 0.0, false, {1, 1, 1}, true},
      {cfd::VansModel::B, CouplingScheme::explicit_, VoidFractionModel::divided, 0.0, true, {1, 1, 1}, true},
  };
  for (const auto& v : variants) {
    const Result r = run(v);
    std::printf("  model %s %s vf %d smoothing %.0f d %s, %d blocks: |P_p + J_f|/sum|J| max %.2e (sum|J| = %.3e N s, |dP_p| = %.3e, sum m|v0| = %.3e)\n",
                v.model == cfd::VansModel::A ? "A" : "B", v.scheme == CouplingScheme::implicit ? "implicit" : "explicit",
                int(v.vf), v.smoothing_d, v.periodic_x ? "x periodic" : "closed", v.blocks[0] * v.blocks[1] * v.blocks[2], r.worst_rel, r.J_abs, r.P_end, r.P_scale);
    EXPECT_GT(r.J_abs, 0.05 * r.P_scale);  // the exchange did work (not a trivially balanced zero)
    EXPECT_LT(r.worst_rel, 1e-9);
    if (v.virtual_mass) {  // the lag is real: without the pending reaction the balance is off by far more
      std::printf("    virtual mass: without the pending last-interval reaction %.2e\n", r.worst_unlagged);
      EXPECT_GT(r.worst_unlagged, 1e3 * r.worst_rel);
    }
  }
}
