// Reading TOML input files (jobs, printer profiles) with full error reporting.
//
// A ConfigTable wraps one TOML table. Every getter checks the type and range of its value and
// records a Diagnostic (file:line:column, key, value, what was expected) instead of throwing, so
// that all problems of a file are reported at once. Every key that is read is marked as used; at
// the end ReportUnused() flags every key that was given but never read, in every table created from
// the same root (pbrt-v4's ReportUnused idea). Not thread-safe; input is read on one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/enum_names.h"
#include "common/error.h"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace hogel {

// The largest job or profile file read, in bytes.
inline constexpr int64_t kMaxConfigBytes = int64_t(1) << 20;

class ConfigTable {
 public:
  // Parses `path`. A missing file, one that is not a regular file or is larger than
  // kMaxConfigBytes, a syntax error, or keys and nesting too deep to parse safely become a
  // diagnostic and an empty optional.
  static std::optional<ConfigTable> ParseFile(const std::string& path, Diagnostics* diags);
  // Parses TOML text; `file` names it in messages.
  static std::optional<ConfigTable> ParseText(const std::string& text, const std::string& file,
                                              Diagnostics* diags);

  const std::string& File() const;
  bool Has(std::string_view key) const;

  // Getters: return `fallback` when the key is absent; on a wrong type or an out-of-range value
  // they record a diagnostic and return `fallback`. Ranges are inclusive.
  double Number(std::string_view key, double fallback, double min, double max);
  // Like Number() but the bounds are exclusive: min < value < max.
  double NumberOpen(std::string_view key, double fallback, double min, double max);
  int64_t Integer(std::string_view key, int64_t fallback, int64_t min, int64_t max);
  bool Bool(std::string_view key, bool fallback);
  // With a non-empty `allowed`, the value must be one of them (the message lists them).
  std::string String(std::string_view key, std::string fallback,
                     const std::vector<std::string>& allowed = {});
  // A name from a closed set (common/enum_names.h): the value it names; `fallback` when absent
  // or, with a diagnostic listing the valid names, when it names nothing in the set.
  template <typename E>
  E Enum(std::string_view key, E fallback) {
    const std::string name = String(key, std::string(Name(fallback)), AllNames<E>());
    return FromName<E>(name).value_or(fallback);
  }
  // A fixed-length array of numbers / integers, each in [min, max].
  std::vector<double> Numbers(std::string_view key, std::vector<double> fallback, size_t count,
                              double min, double max);
  std::vector<int64_t> Integers(std::string_view key, std::vector<int64_t> fallback, size_t count,
                                int64_t min, int64_t max);

  // A sub-table; empty when absent (or, with a diagnostic, when not a table).
  std::optional<ConfigTable> Table(std::string_view key);
  // An array of tables ([[key]]); empty when absent.
  std::vector<ConfigTable> Tables(std::string_view key);
  // True when `key` holds a table (no diagnostic, does not mark it used).
  bool IsTable(std::string_view key) const;
  // True when `key` holds a string (no diagnostic, does not mark it used).
  bool IsString(std::string_view key) const;

  // Records a diagnostic at the location of `key` (dotted path from this table, e.g.
  // "hologram.hogels"), or at the table itself when the key is absent.
  void Error(std::string_view key, const std::string& message);
  // Flags every key, in this table and every table reached from the same root, that was never read.
  void ReportUnused();
  // Flags every key of this table not read so far with `message` (instead of ReportUnused's
  // "unknown key"): for a mode that takes only the keys it has read. A near miss of a key it
  // read is left to ReportUnused, which suggests the key.
  void RefuseUnread(const std::string& message);

  // "prefix.key", the name used in messages.
  std::string KeyName(std::string_view key) const;

 private:
  struct Shared;
  ConfigTable(std::shared_ptr<Shared> shared, size_t entry);
  const toml::node* Get(std::string_view key);
  void TypeError(std::string_view key, const toml::node& node, const char* expected);
  // The value at `key` as `read` gives it (nullopt: a type error naming `kind`), or `fallback`
  // when absent or (an error naming `range`) when `in_range` refuses it.
  template <typename T, typename Read, typename InRange>
  T Ranged(std::string_view key, T fallback, const char* kind, const Read& read,
           const InRange& in_range, const std::string& range);

  std::shared_ptr<Shared> shared_;
  size_t entry_ = 0;
};

}  // namespace hogel
