#include "grainflow/dem/materials.hpp"

#include <string>

#include "grainflow/core/error.hpp"

namespace gf::dem {

namespace {
std::string key(const char* table, std::size_t i, const char* field) {
  return std::string(table) + "[" + std::to_string(i) + "]." + field;
}
}  // namespace

Materials::Materials(std::vector<Material> types, std::vector<MaterialPair> pairs)
    : types_(std::move(types)), pairs_(std::move(pairs)) {
  using core::InputError;
  using core::to_str;
  if (types_.empty()) throw InputError("materials", "[]", "at least one material", "-");
  for (std::size_t i = 0; i < types_.size(); ++i) {
    const Material& m = types_[i];
    core::require_positive(key("materials", i, "density"), m.density, "kg/m^3");
    // LIGGGHTS refuses E < 5e6 Pa (docs/theory/contact.md §1.3); we check the same range.
    if (!(m.youngs_modulus >= 5e6))
      throw InputError(key("materials", i, "youngs_modulus"), to_str(m.youngs_modulus), ">= 5e6", "Pa",
                       "softer materials are refused as in LIGGGHTS; the time step bound scales with 1/sqrt(E)");
    core::require_range(key("materials", i, "poisson_ratio"), m.poisson_ratio, -1.0, 0.5, true, true, "-");
    for (std::size_t j = 0; j < i; ++j)
      if (!m.name.empty() && types_[j].name == m.name)
        throw InputError(key("materials", i, "name"), m.name, "a name not used by another material", "-");
  }
  const int nt = n_types();
  std::vector<int> seen(static_cast<std::size_t>(nt * nt), -1);
  mixed_.assign(static_cast<std::size_t>(nt * nt), PairMaterial{});
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const MaterialPair& p = pairs_[k];
    const std::string allowed_type = "[0, " + std::to_string(nt - 1) + "]";
    if (p.a < 0 || p.a >= nt) throw InputError(key("material_pairs", k, "a"), std::to_string(p.a), allowed_type, "-");
    if (p.b < 0 || p.b >= nt) throw InputError(key("material_pairs", k, "b"), std::to_string(p.b), allowed_type, "-");
    // LIGGGHTS accepts 0.05 < e <= 1 (docs/theory/contact.md §1.3).
    core::require_range(key("material_pairs", k, "restitution"), p.restitution, 0.05, 1.0, true, false, "-");
    if (!(p.friction >= 0.0))
      throw InputError(key("material_pairs", k, "friction"), to_str(p.friction), ">= 0", "-");
    if (!(p.rolling_friction >= 0.0))
      throw InputError(key("material_pairs", k, "rolling_friction"), to_str(p.rolling_friction), ">= 0", "-");
    const int ab = p.a * nt + p.b, ba = p.b * nt + p.a;
    if (seen[ab] >= 0)
      throw InputError(key("material_pairs", k, "a"), std::to_string(p.a) + ", b = " + std::to_string(p.b),
                       "one entry per type pair", "-",
                       "the pair is already given by material_pairs[" + std::to_string(seen[ab]) + "]");
    seen[ab] = seen[ba] = static_cast<int>(k);
    const Material& ta = types_[p.a];
    const Material& tb = types_[p.b];
    const PairMaterial pm = mix_pair_material(ta.youngs_modulus, ta.poisson_ratio, tb.youngs_modulus,
                                              tb.poisson_ratio, p.restitution, p.friction, p.rolling_friction);
    mixed_[ab] = pm;
    mixed_[ba] = pm;
  }
  for (int a = 0; a < nt; ++a)
    for (int b = a; b < nt; ++b)
      if (seen[a * nt + b] < 0)
        throw InputError("material_pairs", "missing (a = " + std::to_string(a) + ", b = " + std::to_string(b) + ")",
                         "one entry for every pair of material types", "-",
                         "restitution, friction and rolling_friction are per type pair (not mixed)");
}

int Materials::index_of(const std::string& name) const {
  for (int i = 0; i < n_types(); ++i)
    if (types_[i].name == name) return i;
  return -1;
}

}  // namespace gf::dem
