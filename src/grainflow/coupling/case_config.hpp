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

std::vector<std::string> interpolation_names();    // [coupling] interpolation
std::vector<std::string> coupling_scheme_names();  // [coupling] coupling

// The coupler configuration of a resolved case with cfd.enabled = true. Throws core::InputError naming the
// key for an inconsistent force set (make_force_set) or an unknown model name.
CouplerConfig coupler_config_from_case(const core::CaseTable& root);

}  // namespace gf::coupling
