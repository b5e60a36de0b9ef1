// The file side of the pipeline: a HogelSink that encodes each hogel image for the printer and
// writes it under the profile's naming pattern, atomically, into the run's output folder,
// recording every finished file in the journal. Per-row layouts collect a row's pages and write one
// multi-page TIFF when the row is complete.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "common/image.h"
#include "formats/encode.h"
#include "formats/image_files.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"

namespace hogel {

// output.depth: a depth image per hogel beside its colour file (formats/encode.h), under
// depth/ with the printer's file pattern, in the same layout (per-row printers: one multi-page
// TIFF per row).
struct DepthOutput {
  bool enabled = false;
  FileFormat format = FileFormat::kExr;  // exr: float Z; tiff, png: 16-bit codes
  Compression compression = Compression::kZip;
  double scale_mm = 0;  // 16-bit codes: mm per code (DepthScaleMm)
};

struct OutputSpec {
  Layout layout = Layout::kPerHogel;
  std::string pattern;  // printer profile's file pattern
  FileFormat format = FileFormat::kTiff;
  Compression compression = Compression::kLzw;
  EncodeSpec encode;
  int grid_nx = 1;       // whole hologram, for {index}
  HogelRect rect;        // the hogels this run writes (per-row files span its columns)
  std::string software;  // written into every file ("hogel 0.2.0")
  std::string job_hash;  // written into every file
  DepthOutput depth;
  // output.preview_pyramid: the levels written (formats/pyramid.h).
  std::vector<int> pyramid_factors;

  // What a run whose manifest says `header` writes for the hogels of `rect`.
  static OutputSpec For(const ManifestHeader& header, const HogelRect& rect);
  FileNaming Naming() const;
};

// Relative path of a hogel's file (per_hogel) or of its row's file (per_row), and of its depth
// file (depth/ and the same pattern): spec.Naming()'s.
std::string HogelFilePath(const OutputSpec& spec, HogelIndex h);
std::string DepthFilePath(const OutputSpec& spec, HogelIndex h);
// What a hogel's file (or page) says about itself: software, job hash and hogel index (depth
// files: also what their values mean).
FileTags HogelTags(const OutputSpec& spec, HogelIndex h, bool depth = false);

// What a writer wrote: the printer (colour) files, the depth files, the preview pyramid's, and the
// thread time spent reducing, encoding and writing the pyramid.
struct WriterTotals {
  int64_t files = 0, bytes_on_disk = 0, bytes_uncompressed = 0;
  int64_t depth_files = 0, depth_bytes = 0;
  int64_t pyramid_files = 0, pyramid_bytes = 0;
  double pyramid_seconds = 0;
};

class HogelFileWriter : public HogelSink {
 public:
  // `dir` and `journal` must outlive the writer.
  HogelFileWriter(OutputSpec spec, const OutputDir& dir, EntryLog* journal);
  ~HogelFileWriter() override;
  // `depth` is required when spec.depth.enabled and ignored otherwise.
  void Consume(HogelIndex hogel, const ImageF& image, const ImageF* depth) override;
  // Rows as they come: each band is encoded (and reduced for the pyramid) into buffers the slot
  // keeps, and EndRows writes the files. The bytes are Consume's.
  RowSink* BeginRows(HogelIndex hogel, int slot) override;
  void EndRows(HogelIndex hogel, int slot, const ImageF* depth) override;

  // What it wrote so far.
  WriterTotals Totals() const;

 private:
  struct Pages {
    std::vector<EncodedImage> colour, depth;
  };
  // One hogel on its way to its files: its encoded image and its pyramid's first level, filled
  // band by band.
  class Stream;
  void Finish(Stream& stream, const ImageF* depth);
  void WriteAndRecord(int row, int col0, int col1, std::span<const EncodedImage> colour,
                      std::span<const EncodedImage> depth);
  void WriteOne(const std::string& rel, int row, int col0, int col1,
                std::span<const EncodedImage> pages, bool depth);
  // The pyramid's files from its first level (the rest reduced from it).
  void WritePyramid(HogelIndex h, const ImageF& first_level);
  // Commits a written file and records it in the journal: its entry.
  ManifestEntry Commit(PendingFile& file, const std::string& rel, int row, int col0, int col1,
                       FileKind kind);

  OutputSpec spec_;
  const OutputDir& dir_;
  EntryLog* journal_;
  std::atomic<int64_t> files_{0}, bytes_on_disk_{0}, bytes_uncompressed_{0};
  std::atomic<int64_t> depth_files_{0}, depth_bytes_{0};
  std::atomic<int64_t> pyramid_files_{0}, pyramid_bytes_{0}, pyramid_ns_{0};
  std::mutex rows_mutex_;
  std::map<int, Pages> pending_rows_;  // per_row: pages by column
  std::map<int, int> pending_count_;
  std::vector<std::unique_ptr<Stream>> streams_;  // BeginRows: one per worker slot
};

}  // namespace hogel
