#include "common/toml_text.h"

#include <sstream>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

namespace hogel {
namespace {

nlohmann::json ToJson(const toml::node& node) {
  if (const toml::table* t = node.as_table()) {
    nlohmann::json j = nlohmann::json::object();
    for (auto&& [key, value] : *t) j[std::string(key.str())] = ToJson(value);
    return j;
  }
  if (const toml::array* a = node.as_array()) {
    nlohmann::json j = nlohmann::json::array();
    for (const toml::node& item : *a) j.push_back(ToJson(item));
    return j;
  }
  if (auto v = node.value_exact<int64_t>()) return *v;
  if (auto v = node.value_exact<double>()) return *v;
  if (auto v = node.value_exact<bool>()) return *v;
  if (auto v = node.value_exact<std::string>()) return *v;
  return nullptr;  // dates and times: hogel writes none
}

}  // namespace

std::string FormatToml(const toml::table& table) {
  std::ostringstream out;
  // Basic strings only (every control character escaped, so a newline in a description stays on
  // one line), non-ASCII kept as it is, floats shortest round-trip (see CMakeLists.txt).
  out << toml::toml_formatter(table, toml::format_flags::allow_unicode_strings);
  return out.str() + "\n";
}

std::string CanonicalJson(const toml::table& table) {
  return ToJson(table).dump();
}

}  // namespace hogel
