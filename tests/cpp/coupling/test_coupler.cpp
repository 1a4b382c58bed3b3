// The coupling loop (cfd_dem_coupler.hpp), one-way: a single glass sphere released from rest in water at
// rest (periodic box, V_cell/V_p = 15, trilinear void fraction with the self-disturbance correction, which in
// one-way coupling removes only the sphere's own volume from α_f) reaches each law's isolated-sphere terminal
// velocity (root of K_p(w) w = (ρ_p − ρ_f) V_p g, docs/settling.md §6) within 0.5 % (the one-way gate).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "coupling_test_util.hpp"
#include "grainflow/core/error.hpp"
#include "grainflow/coupling/cfd_dem_coupler.hpp"

using namespace gf;
using namespace gf::coupling;
using namespace gf::coupling::test;

namespace {

dem::DemConfig glass_config(double dt) {
  dem::DemConfig c;
  c.dt = dt;
  c.gravity = {0.0, 0.0, -kG};
  c.materials = dem::Materials({{"glass", kRhoP, 2149.4e6, 0.3}}, {{0, 0, 0.9, 0.3, 0.0}});
  c.allow_large_dt = true;  // one sphere, no contacts: the Rayleigh bound does not apply (docs/settling.md §3)
  return c;
}

struct Settled {
  double v = 0.0;        // final settling speed [m/s]
  double alpha = 0.0;    // α_f the law used
  double change = 0.0;   // relative change of v over the last 100 intervals
};

Settled settle(drag::DragLaw law, double d, bool correction, double t_end) {
  parallel::Comm comm;
  const double Vp = kPi * d * d * d / 6.0, h = std::cbrt(15.0 * Vp);
  const int n = 6;
  const auto g = grid::Grid::uniform({0, 0, 0}, {n * h, n * h, n * h}, {n, n, n});
  const auto dc = parallel::Decomposition::uniform(g, {true, true, true}, {1, 1, 2}, 1);
  dem::DemSolver dem(glass_config(1e-4), dc, comm);
  dem.particles().add(0, 0, d / 2, kRhoP * Vp, {0.37 * n * h, 0.52 * n * h, 0.61 * n * h}, {}, {});
  dem.setup();
  CouplerConfig cfg;
  cfg.drag = law;
  cfg.forces = make_force_set(cfd::VansModel::B, cfd::PressureForm::modified, {"drag", "buoyancy"}, true, false);
  cfg.fluid = {kRhoF, kMu, {0, 0, -kG}};
  cfg.deposition = {VoidFractionModel::trilinear, 0.0, d / 2};
  cfg.alpha_min = 0.1;
  cfg.coupling_interval = 5;  // Δt_c = 5e-4 s (dissertation Ch. 5)
  cfg.two_way = false;
  cfg.self_disturbance_correction = correction;
  CfdDemCoupler cp(cfg, dc, comm, dem, nullptr);
  const int steps = static_cast<int>(t_end / cp.interval());
  Settled s;
  double v_100 = 0.0;
  for (int k = 0; k < steps; ++k) {
    cp.step();
    if (k == steps - 101) v_100 = -dem.particles().v[0].z;
  }
  s.v = -dem.particles().v[0].z;
  s.alpha = cp.forces().alpha_used[0];
  s.change = std::abs(s.v - v_100) / s.v;
  return s;
}

double law_terminal(drag::DragLaw law, double d) {
  const double F = (kRhoP - kRhoF) * sphere_volume(d) * kG;
  return all_roots([&](double w) { return drag::drag_K(law, {d, w, 1.0, kRhoF, kMu}) * w - F; }, 1e-7, 20.0).front();
}

}  // namespace

TEST(Coupler, OneWaySettlingReachesEachLawsTerminalVelocity) {
  for (auto law : {drag::DragLaw::schiller_naumann, drag::DragLaw::di_felice, drag::DragLaw::gidaspow,
                   drag::DragLaw::gidaspow_cfdem, drag::DragLaw::koch_hill_cfdem, drag::DragLaw::koch_hill_printed,
                   drag::DragLaw::wen_yu, drag::DragLaw::beetstra}) {
    const double d = 3e-3;
    const Settled s = settle(law, d, true, 1.0);  // 1 s ≈ 16 relaxation times m_p v_s/F_net at 3 mm
    const double ref = law_terminal(law, d);
    EXPECT_NEAR(s.alpha, 1.0, 1e-12);  // own volume removed: the law sees α_f = 1 (fixed-point round-off)
    EXPECT_LT(s.change, 1e-4) << drag::drag_law_name(law);  // terminal
    EXPECT_NEAR(s.v, ref, 0.005 * ref) << drag::drag_law_name(law) << ": " << s.v << " vs " << ref;
    std::printf("  one-way 3 mm %-18s v = %.6f m/s, law %.6f m/s, rel. error %+.2e\n",
                drag::drag_law_name(law).c_str(), s.v, ref, s.v / ref - 1.0);
  }
}

// Started from rest the printed Koch–Hill stops at its lower equilibrium (1 mm: 0.03054 m/s, case-settling
// docs/settling.md §6), not at the upper one (0.1238).
TEST(Coupler, PrintedKochHillStopsAtTheLowerRoot) {
  const Settled s = settle(drag::DragLaw::koch_hill_printed, 1e-3, true, 0.3);
  EXPECT_NEAR(s.v, 0.03054, 0.005 * 0.03054);
}

// Without the correction the law sees the sphere's own volume (α_f < 1) and an α-dependent law settles
// slower: the sign and size of the effect the correction removes (Di Felice, V_cell/V_p = 15).
TEST(Coupler, OwnVolumeInAlphaSlowsAHinderedLaw) {
  const Settled raw = settle(drag::DragLaw::di_felice, 3e-3, false, 1.0);
  const double ref = law_terminal(drag::DragLaw::di_felice, 3e-3);
  EXPECT_LT(raw.alpha, 1.0);
  EXPECT_LT(raw.v, ref * 0.995);
  std::printf("  one-way 3 mm di_felice without correction: alpha = %.4f, v = %.5f m/s (%+.2f %%)\n", raw.alpha,
              raw.v, 100.0 * (raw.v / ref - 1.0));
}

// Virtual mass (docs/settling-legacy.md §6) needs the DEM's added mass c_VM ρ_f: a coupler with virtual_mass refuses a DEM whose
// dem.added_mass_density differs (InputError naming the key), accepts the matching one, and an isolated sphere
// released from rest in fluid at rest (Du/Dt = 0) then starts with dv/dt = (ρ_p − ρ_f) g/(ρ_p + c_VM ρ_f)
// (first interval: drag ≈ 0; 1e-3 relative: the drag of the first interval's speed, K v Δt_c/m ≈ 1e-4).
TEST(Coupler, VirtualMassNeedsTheDemAddedMass) {
  parallel::Comm comm;
  const double d = 3e-3, Vp = kPi * d * d * d / 6.0, h = std::cbrt(15.0 * Vp);
  const int n = 6;
  const auto g = grid::Grid::uniform({0, 0, 0}, {n * h, n * h, n * h}, {n, n, n});
  const auto dc = parallel::Decomposition::uniform(g, {true, true, true}, {1, 1, 1}, 1);
  auto make = [&](double added) {
    auto c = glass_config(1e-5);
    c.added_mass_density = added;
    auto dem = std::make_unique<dem::DemSolver>(c, dc, comm);
    dem->particles().add(0, 0, d / 2, kRhoP * Vp, {0.5 * n * h, 0.5 * n * h, 0.5 * n * h}, {}, {});
    dem->setup();
    return dem;
  };
  CouplerConfig cfg;
  cfg.drag = drag::DragLaw::schiller_naumann;
  cfg.forces = make_force_set(cfd::VansModel::B, cfd::PressureForm::modified, {"drag", "buoyancy", "virtual_mass"},
                              true, false, 0.5);
  cfg.fluid = {kRhoF, kMu, {0, 0, -kG}};
  cfg.deposition = {VoidFractionModel::trilinear, 0.0, d / 2};
  cfg.coupling_interval = 5;
  cfg.two_way = false;
  auto bad = make(0.0);
  try {
    CfdDemCoupler cp(cfg, dc, comm, *bad, nullptr);
    ADD_FAILURE() << "a DEM without added mass was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dem.added_mass_density"), std::string::npos) << e.what();
  }
  auto good = make(0.5 * kRhoF);
  CfdDemCoupler cp(cfg, dc, comm, *good, nullptr);
  cp.step();
  const double a = -good->particles().v[0].z / cp.interval();
  EXPECT_NEAR(a, (kRhoP - kRhoF) * kG / (kRhoP + 0.5 * kRhoF), 1e-3 * a);
}
