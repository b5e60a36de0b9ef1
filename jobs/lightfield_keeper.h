// keep_lightfield: the SampleSink that writes a DPP run's raw samples (formats/lightfield.h) into
// OUT/lightfield/: directions.hdt once, and one .hls file per hogel next to where the printer's
// file goes.
#pragma once

#include <atomic>
#include <string>

#include "pipeline/method.h"

namespace hogel {

inline constexpr const char* kLightFieldDir = "lightfield";
inline constexpr const char* kDirectionTableName = "lightfield/directions.hdt";
// Relative path of a hogel's sample file.
std::string HogelSamplesPath(HogelIndex h);

class LightFieldKeeper : public SampleSink {
 public:
  explicit LightFieldKeeper(std::string out_dir) : dir_(std::move(out_dir)) {}
  // Writes the direction table.
  void BeginDirections(int level, const std::vector<int64_t>& triangles,
                       const std::vector<glm::dvec3>& directions,
                       const std::vector<double>& solid_angles) override;
  void ConsumeSamples(HogelIndex hogel, const std::vector<float>& rgb) override;
  int64_t Bytes() const { return bytes_; }

 private:
  std::string dir_;
  uint64_t table_checksum_ = 0;
  std::atomic<int64_t> bytes_{0};
};

}  // namespace hogel
