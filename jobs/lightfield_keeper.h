// keep_lightfield: the SampleSink that writes a DPP run's raw samples (formats/lightfield.h) into
// OUT/lightfield/: directions.hdt once, and one .hls file per hogel. Every file is journaled like
// the printer's files (FileKind kDirectionTable / kLightFieldSamples), so resume verifies them and
// a fresh run removes exactly them.
#pragma once

#include <atomic>
#include <string>

#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/output_layout.h"
#include "pipeline/method.h"

namespace hogel {

class LightFieldKeeper : public SampleSink {
 public:
  LightFieldKeeper() = default;
  // Keeps the direction table in memory until Start() (the method is built before the output
  // folder is touched).
  void BeginDirections(int frequency, const std::vector<int64_t>& triangles,
                       const std::vector<glm::dvec3>& directions,
                       const std::vector<double>& solid_angles) override;
  // Writes the direction table into `dir`; from now on samples go there. Both must outlive the
  // keeper's use.
  // `write_table` false: another process of the run writes it (an MPI rank other than 0).
  void Start(const OutputDir& dir, EntryLog* journal, bool write_table = true);
  void ConsumeSamples(HogelIndex hogel, const std::vector<float>& rgb,
                      const SampleLeaves* leaves) override;
  int64_t Bytes() const { return bytes_; }

 private:
  void Write(const std::string& rel, const std::string& bytes, FileKind kind, HogelIndex h);

  const OutputDir* dir_ = nullptr;
  EntryLog* journal_ = nullptr;
  std::string table_bytes_;
  uint64_t table_checksum_ = 0;
  std::atomic<int64_t> bytes_{0};
};

}  // namespace hogel
