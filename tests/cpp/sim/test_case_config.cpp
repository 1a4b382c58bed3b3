// The engine's configuration from the resolved case: each layer reads its own keys
// (dem/cfd/coupling/sim case_config), an engine refusal names the case key, and a
// case that did not come through the schema is an error naming the missing key.
#include <gtest/gtest.h>

#include <string>

#include "grainflow/cfd/case_config.hpp"
#include "grainflow/core/case_table.hpp"
#include "grainflow/coupling/case_config.hpp"
#include "grainflow/dem/case_config.hpp"
#include "grainflow/sim/case_config.hpp"

using namespace gf;
using core::CaseArray;
using core::CaseMap;
using core::CaseValue;

namespace {

CaseValue V(double x) { return CaseValue{x}; }
CaseValue I(std::int64_t x) { return CaseValue{x}; }
CaseValue B(bool x) { return CaseValue{x}; }
CaseValue S(const char* x) { return CaseValue{std::string(x)}; }
CaseValue L(std::initializer_list<CaseValue> xs) { return CaseValue{CaseArray(xs)}; }
CaseValue T(std::initializer_list<std::pair<const std::string, CaseValue>> xs) { return CaseValue{CaseMap(xs)}; }

// A resolved coupled case as grainflow.case produces it (every default filled).
CaseValue coupled_case() {
  return T({
      {"simulation", T({{"seed", I(3)}, {"coupling_interval", I(50)}})},
      {"domain", T({{"lo", L({V(0), V(0), V(0)})},
                    {"hi", L({V(0.02), V(0.02), V(0.04)})},
                    {"cells", L({I(4), I(4), I(8)})},
                    {"periodic", L({B(false), B(false), B(false)})},
                    {"blocks", L({I(1), I(1), I(2)})},
                    {"load_balance_every", I(0)},
                    {"remove_outside", L({S("z_hi")})}})},
      {"dem", T({{"dt", V(1e-6)}, {"gravity", L({V(0), V(0), V(-9.81)})}, {"skin", V(5e-4)},
                 {"allow_large_dt", B(false)}, {"v_impact", V(1.0)}, {"rolling_friction", S("cdt")},
                 {"tangential_damping", B(true)}, {"limit_force", B(false)}, {"history_lifetime", S("contact")},
                 {"coulomb_cap", S("spring+dashpot")}, {"frozen_mass", S("real")}, {"torsion_torque", B(false)},
                 {"eta_r", V(0.3)}, {"max_overlap_fraction", V(0.05)}, {"threads", I(1)}})},
      {"materials", L({T({{"name", S("glass")}, {"density", V(2500.0)}, {"youngs_modulus", V(2.1494e9)},
                          {"poisson_ratio", V(0.3)}})})},
      {"material_pairs", L({T({{"a", S("glass")}, {"b", S("glass")}, {"restitution", V(0.98)},
                               {"friction", V(0.48)}, {"rolling_friction", V(0.005)}})})},
      {"cfd", T({{"enabled", B(true)}, {"rho_f", V(1000.0)}, {"nu_f", V(1e-6)}, {"vans_model", S("A")},
                 {"pressure", S("modified")}, {"stress_form", S("standard")}, {"dt", V(5e-5)},
                 {"cfl_max", V(0.5)}, {"cfl_stop", V(1.0)}, {"pressure_gradient", L({V(0), V(0), V(0)})},
                 {"boundary", T({{"z_hi", T({{"kind", S("atmosphere")}, {"pressure", V(0.0)}})}})},
                 {"pressure_solver", T({{"kind", S("pfmg_pcg")}, {"tolerance", V(1e-8)}, {"max_iterations", I(200)}})},
                 {"mean_velocity_control", T({{"enabled", B(false)}, {"axis", S("x")}, {"velocity", V(0.0)}})}})},
      {"coupling", T({{"drag", S("gidaspow")}, {"void_fraction", S("divided")}, {"void_fraction_bandwidth", V(0.0)},
                      {"alpha_min", V(0.1)}, {"interpolation", S("trilinear")}, {"coupling", S("implicit")},
                      {"smoothing_length", V(0.0)},
                      {"forces", L({S("drag"), S("pressure_gradient"), S("viscous"), S("buoyancy"), S("virtual_mass")})},
                      {"virtual_mass_coefficient", V(0.5)}, {"buoyancy", B(true)}, {"legacy_no_buoyancy", B(false)},
                      {"two_way", B(true)}, {"self_disturbance_correction", B(false)}})},
  });
}

CaseMap& section(CaseValue& root, const char* name) { return std::get<CaseMap>(std::get<CaseMap>(root.v)[name].v); }

std::string refused_key(const CaseValue& root) {
  try {
    sim::fluid_config_from_case(core::CaseTable::root(root));
    dem::dem_config_from_case(core::CaseTable::root(root));
  } catch (const core::InputError& e) {
    return e.key();
  }
  return "";
}

}  // namespace

TEST(CaseConfig, EachLayerReadsItsKeys) {
  const CaseValue c = coupled_case();
  const auto root = core::CaseTable::root(c);
  const dem::DemConfig d = dem::dem_config_from_case(root);
  EXPECT_EQ(d.dt, 1e-6);
  EXPECT_EQ(d.contact.rolling, dem::RollingModel::cdt);
  EXPECT_EQ(d.contact.coulomb_cap, dem::CoulombCap::spring_dashpot);
  EXPECT_EQ(d.contact.history_lifetime, dem::HistoryLifetime::contact);
  EXPECT_EQ(*d.skin, 5e-4);
  EXPECT_TRUE(d.remove_outside[5]);
  EXPECT_FALSE(d.remove_outside[4]);
  EXPECT_EQ(d.materials.n_types(), 1);
  EXPECT_DOUBLE_EQ(d.added_mass_density, 0.5 * 1000.0);  // virtual mass on: c_VM ρ_f

  const sim::FluidConfig f = sim::fluid_config_from_case(root);
  EXPECT_EQ(f.vans.model, cfd::VansModel::A);
  EXPECT_EQ(f.vans.bc[5].type, cfd::BcType::atmosphere);
  EXPECT_EQ(f.vans.bc[0].type, cfd::BcType::wall);  // not given, axis not periodic
  EXPECT_EQ(f.vans.gravity.z, -9.81);
  EXPECT_EQ(f.coupler.drag, coupling::drag::DragLaw::gidaspow);
  EXPECT_EQ(f.coupler.deposition.model, coupling::VoidFractionModel::divided);
  EXPECT_TRUE(f.coupler.forces.virtual_mass);
  EXPECT_DOUBLE_EQ(f.coupler.fluid.mu_f, 1e-3);  // μ_f = ρ_f ν_f
  EXPECT_EQ(f.coupler.coupling_interval, 50);

  const auto models = sim::selected_models(root);
  ASSERT_GE(models.size(), 4u);
  EXPECT_EQ(models[0].key, "dem.rolling_friction");
  EXPECT_EQ(models[0].name, "cdt");
  bool drag = false;
  for (const auto& m : models) drag = drag || (m.key == "coupling.drag" && m.name == "gidaspow");
  EXPECT_TRUE(drag);
}

TEST(CaseConfig, RefusalsNameTheCaseKey) {
  {
    CaseValue c = coupled_case();
    section(c, "cfd")["pressure_gradient"] = L({V(1.0), V(2.0), V(0.0)});
    EXPECT_EQ(refused_key(c), "cfd.pressure_gradient");
  }
  {
    CaseValue c = coupled_case();
    section(c, "cfd")["pressure_gradient"] = L({V(1.0), V(0.0), V(0.0)});
    std::get<CaseMap>(section(c, "cfd")["mean_velocity_control"].v)["enabled"] = B(true);
    EXPECT_EQ(refused_key(c), "cfd.pressure_gradient");  // one drive at a time
  }
  {
    CaseValue c = coupled_case();
    section(c, "coupling")["forces"] = L({S("drag"), S("buoyancy")});  // Model A without its pressure forces
    EXPECT_EQ(refused_key(c), "coupling.forces");
  }
  {
    CaseValue c = coupled_case();
    section(c, "dem")["rolling_friction"] = S("epsd3");
    EXPECT_EQ(refused_key(c), "dem.rolling_friction");
  }
  {
    CaseValue c = coupled_case();
    section(c, "cfd")["dt"] = V(2.5e-5);  // two fluid steps per interval: the engine makes one
    const auto root = core::CaseTable::root(c);
    try {
      sim::simulation_from_case(root, {});
      FAIL() << "cfd.dt = Δt_c/2 accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.key(), "cfd.dt");
    }
  }
}

TEST(CaseConfig, UnresolvedCaseIsAnErrorNamingTheKey) {
  CaseValue c = coupled_case();
  section(c, "dem").erase("v_impact");
  try {
    dem::dem_config_from_case(core::CaseTable::root(c));
    FAIL() << "missing key accepted";
  } catch (const core::InputError&) {
    FAIL() << "a missing key is not a user's range error";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("dem.v_impact"), std::string::npos) << e.what();
  }
  CaseValue w = coupled_case();
  section(w, "dem")["threads"] = V(1.5);
  try {
    dem::dem_config_from_case(core::CaseTable::root(w));
    FAIL() << "a real for an integer accepted";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("dem.threads"), std::string::npos) << e.what();
  }
}

TEST(CaseConfig, RegistriesListTheNamesTheySelect) {
  for (const auto& n : dem::rolling_model_names())
    EXPECT_EQ(dem::rolling_model_name(dem::rolling_model_from_name("k", n)), n);
  for (const auto& n : cfd::vans_model_names()) {
    CaseValue c = coupled_case();
    section(c, "cfd")["vans_model"] = S(n.c_str());
    if (n == "B") section(c, "coupling")["forces"] = L({S("drag"), S("buoyancy")});
    EXPECT_EQ(cfd::vans_model_name(cfd::vans_config_from_case(core::CaseTable::root(c)).model), n);
  }
}
