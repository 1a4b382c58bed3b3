// Bad input is refused at entry with the case-file key, the value and the
// allowed range; instabilities stop the run (docs/theory/contact.md §1.3, docs/theory/integration.md §2.4;
// ARCHITECTURE.md "Errors speak the user's language"). Also frozen particles
// and the close-pair hook.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "dem_test_util.hpp"

namespace gf::dem::test {
namespace {

template <class F>
std::string input_error_key(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.key();
  }
  return "<no InputError>";
}

TEST(DemInput, MaterialValuesAreChecked) {
  auto mat = [](double rho, double E, double nu) { return std::vector<Material>{{"glass", rho, E, nu}}; };
  const std::vector<MaterialPair> ok_pair{{0, 0, 0.9, 0.5, 0.01}};
  EXPECT_EQ(input_error_key([&] { Materials(mat(0.0, 1e9, 0.3), ok_pair); }), "materials[0].density");
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 4.9e6, 0.3), ok_pair); }), "materials[0].youngs_modulus");
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 1e9, 0.5), ok_pair); }), "materials[0].poisson_ratio");
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 1e9, -1.0), ok_pair); }), "materials[0].poisson_ratio");
  EXPECT_NO_THROW(Materials(mat(2500, 5e6, 0.49), ok_pair));
  auto pair = [](double e, double mu, double mur) { return std::vector<MaterialPair>{{0, 0, e, mu, mur}}; };
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 1e9, 0.3), pair(0.05, 0.5, 0.0)); }),
            "material_pairs[0].restitution");
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 1e9, 0.3), pair(1.01, 0.5, 0.0)); }),
            "material_pairs[0].restitution");
  EXPECT_NO_THROW(Materials(mat(2500, 1e9, 0.3), pair(1.0, 0.0, 0.0)));
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 1e9, 0.3), pair(0.9, -0.1, 0.0)); }),
            "material_pairs[0].friction");
  EXPECT_EQ(input_error_key([&] { Materials(mat(2500, 1e9, 0.3), pair(0.9, 0.1, -0.1)); }),
            "material_pairs[0].rolling_friction");
  // Two types need three pairs, each once.
  const std::vector<Material> two{{"glass", 2500, 1e9, 0.3}, {"wall", 1200, 3e9, 0.35}};
  EXPECT_EQ(input_error_key([&] { Materials(two, {{0, 0, 0.9, 0.5, 0}, {1, 1, 0.9, 0.5, 0}}); }), "material_pairs");
  EXPECT_EQ(input_error_key([&] {
              Materials(two, {{0, 0, 0.9, 0.5, 0}, {0, 1, 0.9, 0.5, 0}, {1, 0, 0.9, 0.5, 0}, {1, 1, 0.9, 0.5, 0}});
            }),
            "material_pairs[2].a");
  EXPECT_EQ(input_error_key([&] { Materials(two, {{0, 2, 0.9, 0.5, 0}}); }), "material_pairs[0].b");
  try {
    Materials(mat(2500, 1e6, 0.3), ok_pair);
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("materials[0].youngs_modulus = 1000000 Pa"), std::string::npos) << m;
    EXPECT_NE(m.find(">= 5e6"), std::string::npos) << m;
  }
}

TEST(DemInput, ParticlesAndWallsAreChecked) {
  parallel::Decomposition none;
  parallel::Comm comm;
  {
    DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
    s.particles().add(3, 0, -1e-3, 1e-5, {}, {}, {});
    EXPECT_EQ(input_error_key([&] { s.setup(); }), "particles[id=3].radius");
  }
  {
    DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
    s.particles().add(4, 1, kR, 1e-5, {}, {}, {});
    EXPECT_EQ(input_error_key([&] { s.setup(); }), "particles[id=4].type");
  }
  {
    DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
    s.particles().add(4, 0, kR, 1e-5, {}, {}, {});
    s.particles().add(4, 0, kR, 1e-5, {0.01, 0, 0}, {}, {});
    EXPECT_EQ(input_error_key([&] { s.setup(); }), "particles.id");
  }
  {
    const parallel::Decomposition d = make_decomp({0, 0, 0}, {0.01, 0.01, 0.01}, {false, false, false}, {1, 1, 1});
    DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), d, comm);
    s.particles().add(0, 0, kR, 1e-5, {0.02, 0.005, 0.005}, {}, {});
    EXPECT_EQ(input_error_key([&] { s.setup(); }), "particles[id=0].x");
  }
  {
    DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
    EXPECT_EQ(input_error_key([&] { s.add_plane_wall({}, {0, 0, 0}, 0); }), "walls[0].normal");
    EXPECT_EQ(input_error_key([&] { s.add_plane_wall({}, {0, 0, 1}, 5); }), "walls[0].type");
    EXPECT_EQ(input_error_key([&] { s.add_rect_wall({}, {1, 0, 0}, {1, 1, 0}, 0, false); }), "walls[0].edge_b");
  }
  EXPECT_EQ(input_error_key([&] { DemSolver(make_config(0.0, 0.9, 0.5, 0.0), none, comm); }), "dem.dt");
  EXPECT_EQ(input_error_key([&] { WallMotion::piecewise({{0.1, {{}}}}); }), "walls.motion.segments[0].t_start");
}

// docs/theory/integration.md §2.4: Δt above 0.2 min(Δt_R, t_H) is refused, with the reason;
// allow_large_dt runs anyway. 3 mm glass: 0.2 Δt_R = 1.77 µs.
TEST(DemInput, TimeStepAboveTheBoundIsRefused) {
  parallel::Decomposition none;
  parallel::Comm comm;
  DemConfig cfg = make_config(2e-6, 0.9, 0.5, 0.0);
  {
    DemSolver s(cfg, none, comm);
    s.particles().add(0, 0, kR, sphere_mass(kR), {}, {}, {});
    try {
      s.setup();
      ADD_FAILURE() << "no error";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.key(), "dem.dt");
      const std::string m = e.what();
      EXPECT_NE(m.find("Rayleigh"), std::string::npos) << m;
      EXPECT_NE(m.find("allow_large_dt"), std::string::npos) << m;
    }
    // Values of the documented table (docs/theory/integration.md §2.4, d = 3 mm): Δt_R = 8.85e-6 s, t_H(1 m/s) ≈ 3.6e-5 s.
    EXPECT_NEAR(s.rayleigh_time(), 8.85e-6, 0.01e-6);
  }
  cfg.allow_large_dt = true;
  DemSolver s(cfg, none, comm);
  s.particles().add(0, 0, kR, sphere_mass(kR), {}, {}, {});
  EXPECT_NO_THROW(s.setup());
  cfg.allow_large_dt = false;
  cfg.dt = 1.7e-6;
  DemSolver s2(cfg, none, comm);
  s2.particles().add(0, 0, kR, sphere_mass(kR), {}, {}, {});
  EXPECT_NO_THROW(s2.setup());
}

// Overlap beyond max_overlap_fraction and non-finite states stop the run.
TEST(DemInput, CheckHealthStopsUnstableRuns) {
  parallel::Decomposition none;
  parallel::Comm comm;
  DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
  s.particles().add(0, 0, kR, sphere_mass(kR), {0, 0, 0}, {}, {});
  s.particles().add(1, 0, kR, sphere_mass(kR), {2 * kR - 0.1 * kR, 0, 0}, {}, {});  // 10 % overlap
  s.setup();
  EXPECT_NEAR(s.max_overlap_ratio(), 0.1, 1e-12);
  EXPECT_THROW(s.check_health(), core::InstabilityError);
  DemSolver t(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
  t.particles().add(0, 0, kR, sphere_mass(kR), {0, 0, 0}, {}, {});
  t.setup();
  EXPECT_NO_THROW(t.check_health());
  t.particles().v[0].x = std::nan("");
  EXPECT_THROW(t.check_health(), core::InstabilityError);
}

// A frozen particle is not integrated but pushes back. With frozen_mass =
// "infinite" the free sphere (mass m) sees m* = m and rebounds with e, as
// from a wall with R* = r/2. With the default "real" (LIGGGHTS: the frozen
// partner keeps its mass in m* = m/2) the dashpot is sqrt(2) weaker than the
// inertia m needs, so the rebound is livelier: compared with the ODE
// m δ'' = −k_n δ − γ_n(m* = m/2) δ' (0.5 %, as the impact tests).
TEST(DemFrozen, FrozenPartnerTakesPartInContacts) {
  const double e = 0.7, v0 = 0.5, m = sphere_mass(kR);
  const double E_eff = kE / (2 * (1 - kNu * kNu));
  for (int mode = 0; mode < 2; ++mode) {
    parallel::Decomposition none;
    parallel::Comm comm;
    DemConfig cfg = make_config(2e-7, e, 0.5, 0.0);
    cfg.contact.frozen_mass = mode == 0 ? FrozenMass::real : FrozenMass::infinite;
    DemSolver s(cfg, none, comm);
    s.particles().add(0, 0, kR, m, {0, 0, 0}, {}, {}, kFrozen);
    s.particles().add(1, 0, kR, m, {2.2 * kR, 0, 0}, {-v0, 0, 0}, {});
    s.setup();
    s.run(5000);
    const auto& p = s.particles();
    const int f = p.id[0] == 0 ? 0 : 1, m1 = 1 - f;
    EXPECT_EQ(p.x[f], Vec3{});
    EXPECT_EQ(p.v[f], Vec3{});
    const double e_sim = p.v[m1].x / v0;
    const double e_ref = mode == 0 ? hertz_ode(E_eff, 0.5 * kR, 0.5 * m, e, v0, m).restitution : e;
    std::printf("[ frozen %s ] restitution %.5f vs %.5f\n", mode == 0 ? "real" : "infinite", e_sim, e_ref);
    EXPECT_NEAR(e_sim, e_ref, 0.005 * e_ref);
    if (mode == 0) {
      EXPECT_GT(e_sim, e * 1.05);
    }
  }
}

// Particles flagged kNoContacts pass through others.
TEST(DemFrozen, NoContactsParticlesAreIgnored) {
  parallel::Decomposition none;
  parallel::Comm comm;
  DemSolver s(make_config(2e-7, 0.9, 0.5, 0.0), none, comm);
  const double m = sphere_mass(kR);
  s.particles().add(0, 0, kR, m, {0, 0, 0}, {}, {}, kFrozen | kNoContacts);
  s.particles().add(1, 0, kR, m, {2.2 * kR, 0, 0}, {-0.5, 0, 0}, {});
  s.setup();
  s.run(5000);
  EXPECT_EQ(s.contact_count(), 0);
  const int i = s.particles().id[0] == 1 ? 0 : 1;
  EXPECT_EQ(s.particles().v[i].x, -0.5);
}

// Close-pair hook: pairs with a surface gap in (0, cutoff] are listed.
TEST(DemClosePairs, ListsPairsWithinTheCutoff) {
  parallel::Decomposition none;
  parallel::Comm comm;
  DemSolver s(make_config(1e-7, 0.9, 0.5, 0.0), none, comm);
  const double m = sphere_mass(kR);
  s.particles().add(0, 0, kR, m, {0, 0, 0}, {}, {});
  s.particles().add(1, 0, kR, m, {2 * kR + 1e-4, 0, 0}, {}, {});
  s.particles().add(2, 0, kR, m, {0, 2 * kR + 5e-4, 0}, {}, {});
  s.set_close_pair_cutoff(2e-4);
  s.setup();
  ASSERT_EQ(s.close_pairs().size(), 1u);
  EXPECT_EQ(s.close_pairs()[0].id_i, 0);
  EXPECT_EQ(s.close_pairs()[0].id_j, 1);
  EXPECT_NEAR(s.close_pairs()[0].gap, 1e-4, 1e-15);
  EXPECT_NEAR(s.close_pairs()[0].n.x, -1.0, 1e-15);
  EXPECT_EQ(input_error_key([&] { s.set_close_pair_cutoff(1.0); }), "coupling.close_pair_cutoff");
}

}  // namespace
}  // namespace gf::dem::test
