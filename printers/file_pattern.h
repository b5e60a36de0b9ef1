// File naming patterns of printer profiles: "row_{row:04}/hogel_{row:04}_{col:04}.{ext}".
#pragma once

#include <string>

namespace hogel {

struct PatternFields {
  bool has_col = false, has_row = false, has_index = false;
};

// Checks a pattern's syntax; returns "" if valid, otherwise what is wrong. `fields` reports which
// fields it names.
std::string ParsePattern(const std::string& pattern, PatternFields* fields);
// Expands a valid pattern. `index` is the row-major hogel index in the whole hologram.
std::string ExpandPattern(const std::string& pattern, int col, int row, long long index,
                          const std::string& ext);

}  // namespace hogel
