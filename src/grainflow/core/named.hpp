// gf::core named choices: the table that maps a case-file name to an engine
// enum value, kept next to the model family it selects (STYLE.md §2.1: the
// registered name is the case value). Parsing an unknown name throws
// InputError naming the key and listing the valid names.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "grainflow/core/error.hpp"

namespace gf::core {

template <class E>
struct Named {
  const char* name;
  E value;
};

template <class E, std::size_t N>
std::vector<std::string> names_of(const std::array<Named<E>, N>& table) {
  std::vector<std::string> out;
  for (const auto& e : table) out.emplace_back(e.name);
  return out;
}

template <class E, std::size_t N>
E from_name(const std::array<Named<E>, N>& table, const std::string& key, const std::string& name) {
  std::string allowed = "one of ";
  for (std::size_t k = 0; k < N; ++k) {
    if (name == table[k].name) return table[k].value;
    allowed += (k ? ", " : "") + std::string(table[k].name);
  }
  throw InputError(key, "\"" + name + "\"", allowed, "");
}

template <class E, std::size_t N>
const char* name_of(const std::array<Named<E>, N>& table, E value) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  return "?";
}

}  // namespace gf::core
