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

// Checks a valid pattern over an actual nx x ny grid: every hogel (per_row: every row) gets its own
// file, no name (with the ".partial" suffix of temporary files) is longer than `max_name`
// characters and no path below the output folder longer than `max_path`. (Which names the output
// folder keeps for hogel itself is formats/output_layout.h's rule.) Returns "" when fine, otherwise what is wrong (naming two hogels that collide).
std::string CheckPatternOnGrid(const std::string& pattern, const std::string& ext, int nx, int ny,
                               bool per_row, size_t max_name, size_t max_path);

}  // namespace hogel
