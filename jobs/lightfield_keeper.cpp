#include "jobs/lightfield_keeper.h"

#include <cstdio>
#include <filesystem>

#include "formats/lightfield.h"

namespace hogel {

std::string HogelSamplesPath(HogelIndex h) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/%04d/%04d.hls", kLightFieldDir, h.row, h.col);
  return buf;
}

void LightFieldKeeper::BeginDirections(int level, const std::vector<int64_t>& triangles,
                                       const std::vector<glm::dvec3>& directions,
                                       const std::vector<double>& solid_angles) {
  DirectionTable table;
  table.level = level;
  table.triangles = triangles;
  for (const glm::dvec3& d : directions) {
    table.xyz.insert(table.xyz.end(), {float(d.x), float(d.y), float(d.z)});
  }
  table.solid_angles = solid_angles;
  const std::string path = (std::filesystem::path(dir_) / kDirectionTableName).string();
  table_checksum_ = WriteDirectionTable(path, table);
  bytes_ += int64_t(std::filesystem::file_size(path));
}

void LightFieldKeeper::ConsumeSamples(HogelIndex h, const std::vector<float>& rgb) {
  HogelSamples s{h.col, h.row, table_checksum_, rgb};
  const std::string path = (std::filesystem::path(dir_) / HogelSamplesPath(h)).string();
  WriteHogelSamples(path, s);
  bytes_ += int64_t(rgb.size() * sizeof(float) + 48);
}

}  // namespace hogel
