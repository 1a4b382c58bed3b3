// gf::dem::Materials — per-type (ρ, E, ν) and per-type-pair (e, μ_s, μ_r)
// tables with LIGGGHTS semantics (docs/theory/contact.md §1.2): pair values are given
// as symmetric matrices, never mixed from per-type values. Checked at entry:
// every error names the case-file key ([[materials]] / [[material_pairs]]).
#pragma once

#include <string>
#include <vector>

#include "grainflow/dem/hertz_mindlin_kernel.hpp"

namespace gf::dem {

struct Material {          // one [[materials]] entry
  std::string name;
  double density = 0.0;         // ρ [kg/m^3]
  double youngs_modulus = 0.0;  // E [Pa], ≥ 5e6 (LIGGGHTS refuses softer)
  double poisson_ratio = 0.0;   // ν [-], in (−1, 0.5)
};

struct MaterialPair {      // one [[material_pairs]] entry, a and b are type indices (0-based)
  int a = 0, b = 0;
  double restitution = 0.0;       // e [-], in (0.05, 1]
  double friction = 0.0;          // μ_s [-], ≥ 0
  double rolling_friction = 0.0;  // μ_r [-], ≥ 0
};

class Materials {
 public:
  Materials() = default;
  // Validates every value (InputError with the key, e.g. materials[1].youngs_modulus)
  // and requires exactly one entry per unordered type pair.
  Materials(std::vector<Material> types, std::vector<MaterialPair> pairs);

  int n_types() const { return static_cast<int>(types_.size()); }
  const Material& type(int t) const { return types_[t]; }
  int index_of(const std::string& name) const;  // -1 if unknown
  // Mixed constants of the type pair (a, b), symmetric.
  const PairMaterial& pair(int a, int b) const { return mixed_[a * n_types() + b]; }
  const std::vector<PairMaterial>& pair_table() const { return mixed_; }  // [a * n_types + b]
  const std::vector<Material>& types() const { return types_; }
  const std::vector<MaterialPair>& pairs() const { return pairs_; }

 private:
  std::vector<Material> types_;
  std::vector<MaterialPair> pairs_;
  std::vector<PairMaterial> mixed_;
};

}  // namespace gf::dem
