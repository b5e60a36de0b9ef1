#include "formats/hogel_writer.h"

#include <cstdio>
#include <stdexcept>

#include "common/hash.h"
#include "common/stats.h"
#include "formats/pyramid.h"
#include "printers/file_pattern.h"

namespace hogel {

std::string HogelFilePath(const OutputSpec& spec, HogelIndex h) {
  long long index = (long long)h.row * spec.grid_nx + h.col;
  return ExpandPattern(spec.pattern, h.col, h.row, index, FormatExtension(spec.format));
}

std::string DepthFilePath(const OutputSpec& spec, HogelIndex h) {
  long long index = (long long)h.row * spec.grid_nx + h.col;
  return std::string(kDepthDir) + "/" +
         ExpandPattern(spec.pattern, h.col, h.row, index, FormatExtension(spec.depth.format));
}

FileTags HogelTags(const OutputSpec& spec, HogelIndex h, bool depth) {
  FileTags tags;
  tags.software = spec.software;
  tags.fields = {{"job_hash", spec.job_hash},
                 {"hogel_col", std::to_string(h.col)},
                 {"hogel_row", std::to_string(h.row)},
                 {"hogel_index", std::to_string((long long)h.row * spec.grid_nx + h.col)}};
  if (depth && spec.depth.format == FileFormat::kExr) {
    tags.fields.emplace_back("depth", "Z = mm along the line from the plate, +inf: background");
  } else if (depth) {
    char scale[64];
    std::snprintf(scale, sizeof scale, "%.17g", spec.depth.scale_mm);
    tags.fields.emplace_back("depth", "mm = (value - " + std::to_string(kDepthZeroCode) +
                                          ") * depth_scale_mm along the line from the plate, "
                                          "0: background");
    tags.fields.emplace_back("depth_scale_mm", scale);
  }
  return tags;
}

HogelFileWriter::HogelFileWriter(OutputSpec spec, const OutputDir& dir, EntryLog* journal)
    : spec_(std::move(spec)), dir_(dir), journal_(journal) {}

ManifestEntry HogelFileWriter::Commit(PendingFile& file, const std::string& rel, int row, int col0,
                                     int col1, FileKind kind) {
  ManifestEntry e;
  e.path = rel;
  e.row = row;
  e.col0 = col0;
  e.col1 = col1;
  e.bytes = file.Size();
  e.xxh3 = HashHex(file.Hash());
  e.kind = kind;
  file.Commit();
  journal_->Append(e);
  return e;
}

void HogelFileWriter::WriteOne(const std::string& rel, int row, int col0, int col1,
                               std::span<const EncodedImage> pages, bool depth) {
  const FileFormat format = depth ? spec_.depth.format : spec_.format;
  const Compression compression = depth ? spec_.depth.compression : spec_.compression;
  PendingFile file = dir_.Create(rel);
  if (spec_.layout != Layout::kPerRow) {
    WriteImage(file, pages[0], format, compression, HogelTags(spec_, {col0, row}, depth));
  } else {
    std::vector<FileTags> tags;
    for (int c = col0; c < col1; ++c) tags.push_back(HogelTags(spec_, {c, row}, depth));
    WriteMultiPageTiff(file, pages, compression, tags);
  }
  const ManifestEntry e = Commit(file, rel, row, col0, col1, depth ? FileKind::kDepth : FileKind::kHogelImage);
  if (depth) {
    ++depth_files_;
    depth_bytes_ += e.bytes;
    return;
  }
  ++files_;
  bytes_on_disk_ += e.bytes;
  for (const EncodedImage& p : pages) bytes_uncompressed_ += int64_t(p.bytes.size());
}

void HogelFileWriter::WritePyramid(HogelIndex h, const ImageF& image) {
  Stopwatch watch;
  thread_local ImageF levels[2];
  thread_local EncodedImage encoded;
  EncodeSpec spec;  // canonical orientation, 8-bit sRGB RGB, whatever the printer's files are
  const ImageF* finer = &image;
  int finer_factor = 1;
  for (size_t i = 0; i < spec_.pyramid_factors.size(); ++i) {
    const int f = spec_.pyramid_factors[i];
    ImageF& reduced = levels[i % 2];
    ReduceImage(*finer, f / finer_factor, &reduced);  // from the level before: f / finer's factor
    finer = &reduced;
    finer_factor = f;
    EncodeInto(reduced, spec, &encoded);
    const std::string rel = PyramidPath(f, h);
    PendingFile file = dir_.Create(rel);
    WriteImage(file, encoded, FileFormat::kTiff, Compression::kLzw, HogelTags(spec_, h));
    const ManifestEntry e = Commit(file, rel, h.row, h.col, h.col + 1, FileKind::kPyramid);
    ++pyramid_files_;
    pyramid_bytes_ += e.bytes;
  }
  pyramid_ns_ += int64_t(watch.Seconds() * 1e9);
}

// The depth file first: a hogel counts as finished (for --resume) only with both, and its colour
// file is what a reader looks for first.
void HogelFileWriter::WriteAndRecord(int row, int col0, int col1,
                                     std::span<const EncodedImage> colour,
                                     std::span<const EncodedImage> depth) {
  if (spec_.depth.enabled) WriteOne(DepthFilePath(spec_, {col0, row}), row, col0, col1, depth, true);
  WriteOne(HogelFilePath(spec_, {col0, row}), row, col0, col1, colour, false);
}

void HogelFileWriter::Consume(HogelIndex h, const ImageF& image, const ImageF* depth) {
  if (spec_.depth.enabled && !depth) {
    throw std::logic_error("HogelFileWriter: the job records depth but none was given");
  }
  // Per-hogel files: each thread encodes into images it keeps, so that no hogel allocates (and
  // page-faults) fresh multi-megabyte buffers.
  thread_local EncodedImage colour_scratch, depth_scratch;
  const bool per_row = spec_.layout == Layout::kPerRow;
  EncodedImage row_colour, row_depth;  // per-row pages: owned, they wait for the rest of the row
  EncodedImage& encoded = per_row ? row_colour : colour_scratch;
  EncodedImage& encoded_depth = per_row ? row_depth : depth_scratch;
  // The pyramid before the printer file: a hogel counts as finished (for --resume) only with all
  // its files, and its printer file is what a reader looks for first.
  if (!spec_.pyramid_factors.empty()) WritePyramid(h, image);
  EncodeInto(image, spec_.encode, &encoded);
  if (spec_.depth.enabled) {
    EncodeDepthInto(*depth, spec_.encode.orientation, spec_.depth.format == FileFormat::kExr,
                    spec_.depth.scale_mm, &encoded_depth);
  }
  if (!per_row) {
    WriteAndRecord(h.row, h.col, h.col + 1, {&encoded, 1}, {&encoded_depth, 1});
    return;
  }
  const int width = spec_.rect.col1 - spec_.rect.col0;
  Pages pages;
  {
    std::lock_guard<std::mutex> lock(rows_mutex_);
    Pages& row = pending_rows_[h.row];
    row.colour.resize(width);
    row.colour[h.col - spec_.rect.col0] = std::move(encoded);
    if (spec_.depth.enabled) {
      row.depth.resize(width);
      row.depth[h.col - spec_.rect.col0] = std::move(encoded_depth);
    }
    if (++pending_count_[h.row] < width) return;
    pages = std::move(row);
    pending_rows_.erase(h.row);
    pending_count_.erase(h.row);
  }
  // A row's file is named after its first column, whichever hogel completes it.
  WriteAndRecord(h.row, spec_.rect.col0, spec_.rect.col1, pages.colour, pages.depth);
}

}  // namespace hogel
