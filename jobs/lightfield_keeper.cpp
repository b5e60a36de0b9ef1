#include "jobs/lightfield_keeper.h"

#include <cstdio>

#include "common/error.h"
#include "common/file_io.h"
#include "common/hash.h"
#include "formats/lightfield.h"

namespace hogel {

void LightFieldKeeper::BeginDirections(int frequency, const std::vector<int64_t>& triangles,
                                       const std::vector<glm::dvec3>& directions,
                                       const std::vector<double>& solid_angles) {
  DirectionTable table;
  table.frequency = frequency;
  table.triangles = triangles;
  for (const glm::dvec3& d : directions) {
    table.xyz.insert(table.xyz.end(), {float(d.x), float(d.y), float(d.z)});
  }
  table.solid_angles = solid_angles;
  table_bytes_ = EncodeDirectionTable(table, &table_checksum_);
}

void LightFieldKeeper::Write(const std::string& rel, const std::string& bytes, FileKind kind,
                             HogelIndex h) {
  PendingFile file = dir_->Create(rel);
  file.Write(bytes.data(), bytes.size());
  ManifestEntry e;
  e.path = rel;
  e.kind = kind;
  e.row = h.row;
  e.col0 = h.col;
  e.col1 = h.col + 1;
  e.bytes = int64_t(bytes.size());
  e.xxh3 = HashHex(Hash64(bytes));
  file.Commit();
  journal_->Append(e);
  bytes_ += e.bytes;
}

void LightFieldKeeper::Start(const OutputDir& dir, EntryLog* journal, bool write_table) {
  if (table_bytes_.empty()) throw RuntimeError("light field: no direction table to write");
  dir_ = &dir;
  journal_ = journal;
  if (write_table) {
    BriefWriteLock shared_file(dir);  // every shard of the job writes the same table
    Write(kDirectionTableName, table_bytes_, FileKind::kDirectionTable, {0, 0});
  }
  table_bytes_ = std::string();
}

void LightFieldKeeper::ConsumeSamples(HogelIndex h, const std::vector<float>& rgb,
                                      const SampleLeaves* leaves) {
  HogelSamples s{h.col, h.row, table_checksum_, {}, 0, {}, {}, {}};
  if (leaves) {
    s.rgb = leaves->rgb;
    s.directions = rgb.size() / 3;
    s.leaf_starts = leaves->starts;
    s.leaf_levels = leaves->levels;
    s.leaf_gradients = leaves->gradients;
  } else {
    s.rgb = rgb;
  }
  Write(HogelSamplesPath(h), EncodeHogelSamples(s), FileKind::kLightFieldSamples, h);
}

}  // namespace hogel
