// The file side of the pipeline: a HogelSink that encodes each hogel image for the printer and
// writes it under the profile's naming pattern, atomically, into the run's output folder,
// recording every finished file in the journal. Per-row layouts collect a row's pages and write one
// multi-page TIFF when the row is complete.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "common/image.h"
#include "formats/encode.h"
#include "formats/image_files.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"

namespace hogel {

struct OutputSpec {
  Layout layout = Layout::kPerHogel;
  std::string pattern;               // printer profile's file pattern
  FileFormat format = FileFormat::kTiff;
  Compression compression = Compression::kLzw;
  EncodeSpec encode;
  int grid_nx = 1;                   // whole hologram, for {index}
  HogelRect rect;                    // the hogels this run writes (per-row files span its columns)
  std::string software;              // written into every file ("hogel 0.2.0")
  std::string job_hash;              // written into every file
};

// Relative path of a hogel's file (per_hogel) or of its row's file (per_row).
std::string HogelFilePath(const OutputSpec& spec, HogelIndex h);
// What a hogel's file (or page) says about itself: software, job hash and hogel index.
FileTags HogelTags(const OutputSpec& spec, HogelIndex h);

class HogelFileWriter : public HogelSink {
 public:
  // `dir` and `journal` must outlive the writer.
  HogelFileWriter(OutputSpec spec, const OutputDir& dir, Journal* journal);
  void Consume(HogelIndex hogel, const ImageF& image) override;

  int64_t FilesWritten() const { return files_; }
  int64_t BytesOnDisk() const { return bytes_on_disk_; }
  int64_t BytesUncompressed() const { return bytes_uncompressed_; }

 private:
  void WriteAndRecord(const std::string& rel_path, int row, int col0, int col1,
                      const std::vector<EncodedImage>& pages);

  OutputSpec spec_;
  const OutputDir& dir_;
  Journal* journal_;
  std::atomic<int64_t> files_{0}, bytes_on_disk_{0}, bytes_uncompressed_{0};
  std::mutex rows_mutex_;
  std::map<int, std::vector<EncodedImage>> pending_rows_;  // per_row: pages by column
  std::map<int, int> pending_count_;
};

}  // namespace hogel
