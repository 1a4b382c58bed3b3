#include "grainflow/core/case_table.hpp"

#include "grainflow/core/error.hpp"

namespace gf::core {

namespace {
const CaseMap kEmpty;

double as_number(const CaseValue& v, bool& ok) {
  ok = true;
  if (const auto* d = std::get_if<double>(&v.v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v.v)) return static_cast<double>(*i);
  ok = false;
  return 0.0;
}
}  // namespace

CaseTable CaseTable::root(const CaseValue& v) {
  const auto* m = std::get_if<CaseMap>(&v.v);
  if (!m) throw Error("the resolved case must be a table of sections");
  return CaseTable(m, "");
}

bool CaseTable::has(const std::string& key) const {
  if (!t_) return false;
  auto it = t_->find(key);
  return it != t_->end() && !std::holds_alternative<std::monostate>(it->second.v);
}

const CaseValue& CaseTable::at(const std::string& key) const {
  if (!t_ || t_->find(key) == t_->end())
    throw Error("resolved case: key " + key_path(key) +
                " is missing (the engine reads cases resolved by grainflow.case, which fills every default)");
  return t_->at(key);
}

void CaseTable::wrong(const std::string& key, const char* want) const {
  throw Error("resolved case: key " + key_path(key) + " is not " + want +
              " (the engine reads cases resolved by grainflow.case)");
}

double CaseTable::number(const std::string& key) const {
  bool ok;
  const double x = as_number(at(key), ok);
  if (!ok) wrong(key, "a number");
  return x;
}

std::int64_t CaseTable::integer(const std::string& key) const {
  const auto* i = std::get_if<std::int64_t>(&at(key).v);
  if (!i) wrong(key, "an integer");
  return *i;
}

bool CaseTable::boolean(const std::string& key) const {
  const auto* b = std::get_if<bool>(&at(key).v);
  if (!b) wrong(key, "a boolean");
  return *b;
}

const std::string& CaseTable::string(const std::string& key) const {
  const auto* s = std::get_if<std::string>(&at(key).v);
  if (!s) wrong(key, "a string");
  return *s;
}

std::vector<double> CaseTable::numbers(const std::string& key) const {
  const auto* a = std::get_if<CaseArray>(&at(key).v);
  if (!a) wrong(key, "a list of numbers");
  std::vector<double> out;
  out.reserve(a->size());
  for (const auto& e : *a) {
    bool ok;
    out.push_back(as_number(e, ok));
    if (!ok) wrong(key, "a list of numbers");
  }
  return out;
}

namespace {
// The elements of a list of one kind T; false if any element is of another kind.
template <class T>
bool list_of(const CaseValue& v, std::vector<T>& out) {
  const auto* a = std::get_if<CaseArray>(&v.v);
  if (!a) return false;
  for (const auto& e : *a) {
    const auto* x = std::get_if<T>(&e.v);
    if (!x) return false;
    out.push_back(*x);
  }
  return true;
}
}  // namespace

std::vector<std::int64_t> CaseTable::integers(const std::string& key) const {
  std::vector<std::int64_t> out;
  if (!list_of(at(key), out)) wrong(key, "a list of integers");
  return out;
}

std::vector<bool> CaseTable::booleans(const std::string& key) const {
  std::vector<bool> out;
  const auto* a = std::get_if<CaseArray>(&at(key).v);
  if (!a) wrong(key, "a list of booleans");
  for (const auto& e : *a) {  // std::vector<bool> has no element references: not through list_of
    const auto* x = std::get_if<bool>(&e.v);
    if (!x) wrong(key, "a list of booleans");
    out.push_back(*x);
  }
  return out;
}

std::vector<std::string> CaseTable::strings(const std::string& key) const {
  std::vector<std::string> out;
  if (!list_of(at(key), out)) wrong(key, "a list of strings");
  return out;
}

Vec3 CaseTable::vec3(const std::string& key) const {
  const auto v = numbers(key);
  if (v.size() != 3) wrong(key, "a list of 3 numbers");
  return {v[0], v[1], v[2]};
}

CaseTable CaseTable::table(const std::string& key) const {
  if (!has(key)) return CaseTable(&kEmpty, key_path(key));
  const auto* m = std::get_if<CaseMap>(&at(key).v);
  if (!m) wrong(key, "a table");
  return CaseTable(m, key_path(key));
}

std::vector<CaseTable> CaseTable::tables(const std::string& key) const {
  std::vector<CaseTable> out;
  if (!has(key)) return out;
  const auto* a = std::get_if<CaseArray>(&at(key).v);
  if (!a) wrong(key, "an array of tables");
  for (std::size_t k = 0; k < a->size(); ++k) {
    const auto* m = std::get_if<CaseMap>(&(*a)[k].v);
    if (!m) wrong(key, "an array of tables");
    out.emplace_back(m, key_path(key) + "[" + std::to_string(k) + "]");
  }
  return out;
}

}  // namespace gf::core
