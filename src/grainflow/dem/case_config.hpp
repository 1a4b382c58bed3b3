// gf::dem configuration from the resolved case: [dem], [[materials]],
// [[material_pairs]] and domain.remove_outside become a DemConfig here, and
// only here (the keys are declared in python/grainflow/case/schema.py; this
// is their one reader). The model-name tables of the contact options live
// here too: the case value is the registered name.
// Docs: docs/case/dem.md, docs/decisions/0007-one-declaration.md.
#pragma once

#include <string>
#include <vector>

#include "grainflow/core/case_table.hpp"
#include "grainflow/dem/dem_solver.hpp"

namespace gf::dem {

// Registered names of the rolling-resistance models ([dem] rolling_friction), in registry order.
std::vector<std::string> rolling_model_names();
const char* rolling_model_name(RollingModel m);
// Parse a registered name; an unknown one throws core::InputError naming `key` and the valid names.
RollingModel rolling_model_from_name(const std::string& key, const std::string& name);
CoulombCap coulomb_cap_from_name(const std::string& key, const std::string& name);

// The DEM configuration of a resolved case (root table). Throws core::InputError naming the key for a value
// the engine refuses (materials, pairs), core::Error for a case that did not come through the schema.
DemConfig dem_config_from_case(const core::CaseTable& root);

}  // namespace gf::dem
