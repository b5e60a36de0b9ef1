// Tables kept between runs: the interface a method (and `hogel plan`) looks tables up through, and
// where a table came from. The DPP table is found or built through FindOrBuildDppTable
// (pipeline/dpp_table.h); the cache itself lives in jobs/table_cache.h.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "common/enum_names.h"
#include "common/large_alloc.h"
#include "common/run_kinds.h"

namespace hogel {

// Bytes read from a table cache: `bytes` views into `storage`.
struct CachedBytes {
  LargeVector<char> storage;
  std::string_view bytes;
};

// Where precomputed tables are kept between runs (jobs/table_cache.h keeps them in the output
// folder's cache/).
class TableCache {
 public:
  virtual ~TableCache() = default;
  // The bytes kept under exactly `key` (a full description of what determines them), intact; or
  // nullopt. `kind` names the table in file names and messages ("dpp").
  virtual std::optional<CachedBytes> Find(const std::string& kind, const std::string& key) = 0;
  // Bytes Find returned that turned out unusable (`why`): the table is built instead.
  virtual void Reject(const std::string& kind, const std::string& key, const std::string& why) = 0;
  // A table built for `key`, to keep.
  virtual void Keep(const std::string& kind, const std::string& key, LargeVector<char> bytes) = 0;
};

}  // namespace hogel
