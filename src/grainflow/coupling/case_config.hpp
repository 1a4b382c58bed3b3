// gf::coupling configuration from the resolved case: [coupling] (drag law,
// void fraction, force set, exchange) becomes a CouplerConfig here, and only
// here (the keys are declared in python/grainflow/case/schema.py; the force-set
// rules in force_set.cpp). Docs: docs/case/coupling.md,
// docs/decisions/0007-one-declaration.md.
#pragma once

#include <string>
#include <vector>

#include "grainflow/coupling/cfd_dem_coupler.hpp"
#include "grainflow/core/case_table.hpp"

namespace gf::coupling {

std::vector<std::string> coupling_scheme_names();  // [coupling] coupling

// The coupler configuration of a resolved case with cfd.enabled = true. Throws core::InputError naming the
// key for an inconsistent force set (make_force_set) or an unknown model name.
CouplerConfig coupler_config_from_case(const core::CaseTable& root);

// The coupling interval's one rule: at least one DEM step, and exactly one fluid step of dt_fluid [s] per
// interval of coupling_interval × dt_dem [s] (a negative dt_fluid: no fluid). Throws core::InputError naming
// simulation.coupling_interval or cfd.dt.
void check_coupling_interval(int coupling_interval, double dt_dem, double dt_fluid);

// The rules of the void-fraction settings on a decomposition (the diffusion kernel's width fits the box). The
// void fraction checks them when it is built, and the run set-up before, so that `grainflow check` refuses what
// the run would.
void check_deposition(const DepositionSettings& s, const parallel::Decomposition& decomp);

}  // namespace gf::coupling
