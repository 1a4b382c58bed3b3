// Every registered coupling model has its page under docs/models/<family>/<name>.md and is named in the
// Python case schema (STYLE.md §1.4: registered name, doc page name and case value are one string).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "grainflow/coupling/deposition.hpp"
#include "grainflow/coupling/drag/drag_law.hpp"
#include "grainflow/coupling/force_set.hpp"

namespace {
const std::string kRoot = std::string(GF_TEST_DATA_DIR) + "/../..";

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST(RegistryDocs, EveryModelHasAPageAndASchemaEntry) {
  // The case reference is generated from the schema, which takes the names from these registries: a
  // registered model appears there without an edit of the schema.
  const std::string schema = slurp(kRoot + "/docs/case/coupling.md") + slurp(kRoot + "/docs/case/dem.md");
  ASSERT_FALSE(schema.empty());
  for (const auto& n : gf::coupling::drag::drag_law_names()) {
    EXPECT_TRUE(std::ifstream(kRoot + "/docs/models/drag/" + n + ".md").good()) << "missing docs page for drag " << n;
    EXPECT_NE(schema.find("\"" + n + "\""), std::string::npos) << n << " not in the generated case reference";
  }
  for (const auto& n : gf::coupling::void_fraction_model_names()) {
    EXPECT_TRUE(std::ifstream(kRoot + "/docs/models/void_fraction/" + n + ".md").good()) << "missing page for " << n;
    EXPECT_NE(schema.find("\"" + n + "\""), std::string::npos) << n;
  }
  for (const auto& n : gf::coupling::force_names()) {
    EXPECT_NE(schema.find("\"" + n + "\""), std::string::npos) << n;
    if (n == "drag") continue;  // the drag laws have their own folder
    EXPECT_TRUE(std::ifstream(kRoot + "/docs/models/forces/" + n + ".md").good()) << "missing page for force " << n;
  }
}
