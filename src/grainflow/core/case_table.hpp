// gf::core::CaseTable — the resolved case as the engine reads it: a tree of
// tables, arrays and scalars with the key path of every value, so that each
// layer builds its own configuration from the case (`*_config_from_case`) and
// an error names the case-file key. The case is validated and its defaults
// filled by the Python schema (grainflow.case) before it gets here; a missing
// key or a wrong type therefore means a schema/engine mismatch and is reported
// as an internal error naming the key. Docs: docs/decisions/0007-one-declaration.md.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "grainflow/core/vec3.hpp"

namespace gf::core {

struct CaseValue;
using CaseArray = std::vector<CaseValue>;
using CaseMap = std::map<std::string, CaseValue>;

// One value of the case tree. Integers and reals are kept apart (TOML does), bool is its own kind.
struct CaseValue {
  std::variant<std::monostate, bool, std::int64_t, double, std::string, CaseArray, CaseMap> v;
};

// A view of one table of the case with its path ("coupling", "walls[2].motion").
class CaseTable {
 public:
  CaseTable() = default;
  CaseTable(const CaseMap* table, std::string path) : t_(table), path_(std::move(path)) {}
  // The root table of a whole case tree (which must be a table).
  static CaseTable root(const CaseValue& v);

  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const;
  bool empty() const { return t_ == nullptr || t_->empty(); }

  double number(const std::string& key) const;        // a real or an integer
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  Vec3 vec3(const std::string& key) const;
  std::vector<double> numbers(const std::string& key) const;
  std::vector<std::int64_t> integers(const std::string& key) const;
  std::vector<bool> booleans(const std::string& key) const;
  std::vector<std::string> strings(const std::string& key) const;
  // A sub-table; an absent key gives an empty table (optional sections).
  CaseTable table(const std::string& key) const;
  // An array of tables; an absent key gives none.
  std::vector<CaseTable> tables(const std::string& key) const;

 private:
  const CaseValue& at(const std::string& key) const;
  [[noreturn]] void wrong(const std::string& key, const char* want) const;

  const CaseMap* t_ = nullptr;
  std::string path_;
};

}  // namespace gf::core
