// Writing TOML: documents are built as toml::table values by their owners (jobs, printer profiles)
// and printed here by toml++'s own formatter, so strings are always escaped (a newline in a
// description stays valid TOML) and floats are printed as the shortest text that reads back to the
// same double. The same table also gives the canonical form that job hashes are taken of.
#pragma once

#include <string>

namespace toml {
inline namespace v3 {
class table;
}  // namespace v3
}  // namespace toml

namespace hogel {

// The table as TOML text.
std::string FormatToml(const toml::table& table);
// The table as canonical JSON: keys sorted, no white space, integers as integers, floats as the
// shortest text that reads back to the same double, strings escaped as JSON. It depends only on
// the values, never on how a file or the TOML writer lays them out.
std::string CanonicalJson(const toml::table& table);

}  // namespace hogel
