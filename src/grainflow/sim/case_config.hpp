// gf::sim: a whole run from the resolved case. Each layer reads its own keys
// (dem::dem_config_from_case, cfd::vans_config_from_case,
// coupling::coupler_config_from_case); this file reads [domain] and
// [simulation], assembles the Simulation and names the models it selected
// (the "Selecting drag law di_felice" lines of the run log and run.json).
// Docs: docs/decisions/0007-one-declaration.md.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "grainflow/core/case_table.hpp"
#include "grainflow/sim/simulation.hpp"

namespace gf::sim {

// Face coordinates per axis for the stretched axes (empty: uniform), computed from domain.stretching by the
// case layer (grainflow.case.Case.face_coordinates).
using AxisFaces = std::array<std::vector<double>, 3>;

DomainConfig domain_config_from_case(const core::CaseTable& root, const AxisFaces& faces);
// The fluid of a case with cfd.enabled = true.
FluidConfig fluid_config_from_case(const core::CaseTable& root);

// One model the engine selected: the case key and the registered name (lists joined by ", ").
struct ModelSelection {
  std::string key, name;
};
std::vector<ModelSelection> selected_models(const core::CaseTable& root);

// The Simulation of a resolved case (decomposition, DEM, the fluid's configuration; walls and particles are
// added by the caller). Every check the engine makes on the case happens here, so `grainflow check`, which
// calls this and stops, refuses what `grainflow run` refuses, with the same message.
// With log_models, each selected model is logged once ("Selecting drag law: di_felice").
std::unique_ptr<Simulation> simulation_from_case(const core::CaseTable& root, const AxisFaces& faces,
                                                 bool log_models = false);

}  // namespace gf::sim
