#include "formats/hogel_writer.h"

#include <cstdio>
#include <stdexcept>

#include "common/hash.h"
#include "common/parallel.h"
#include "common/stats.h"
#include "formats/pyramid.h"
#include "printers/file_pattern.h"

namespace hogel {

OutputSpec OutputSpec::For(const ManifestHeader& h, const HogelRect& rect) {
  OutputSpec spec;
  spec.layout = h.layout;
  spec.pattern = h.pattern;
  spec.format = h.format;
  spec.compression = h.compression;
  spec.encode.orientation = h.orientation;
  spec.encode.gray = h.channels == PixelFormat::kGray;
  spec.encode.bit_depth = h.bit_depth;
  spec.encode.half_float = h.Linear();
  spec.grid_nx = h.grid_nx;
  spec.rect = rect;
  spec.software = "hogel " + h.provenance.hogel_version;
  spec.job_hash = h.provenance.job_hash;
  if (h.depth) {
    spec.depth.enabled = true;
    spec.depth.format = h.depth->format;
    spec.depth.compression = CompressionsFor(h.depth->format).back();  // lossless, smallest
    spec.depth.scale_mm = h.depth->scale_mm;
  }
  if (h.pyramid) spec.pyramid_factors = h.pyramid->factors;
  return spec;
}

FileNaming OutputSpec::Naming() const {
  return FileNaming{layout, pattern, format, depth.format, grid_nx};
}

WriterTotals HogelFileWriter::Totals() const {
  WriterTotals t;
  t.files = files_;
  t.bytes_on_disk = bytes_on_disk_;
  t.bytes_uncompressed = bytes_uncompressed_;
  t.depth_files = depth_files_;
  t.depth_bytes = depth_bytes_;
  t.pyramid_files = pyramid_files_;
  t.pyramid_bytes = pyramid_bytes_;
  t.pyramid_seconds = double(pyramid_ns_) * 1e-9;
  return t;
}

std::string HogelFilePath(const OutputSpec& spec, HogelIndex h) {
  return spec.Naming().Colour(h);
}

std::string DepthFilePath(const OutputSpec& spec, HogelIndex h) {
  return spec.Naming().Depth(h);
}

FileTags HogelTags(const OutputSpec& spec, HogelIndex h, bool depth) {
  FileTags tags;
  tags.software = spec.software;
  tags.fields = {{"job_hash", spec.job_hash},
                 {"hogel_col", std::to_string(h.col)},
                 {"hogel_row", std::to_string(h.row)},
                 {"hogel_index", std::to_string((long long)h.row * spec.grid_nx + h.col)}};
  if (depth && TraitsOf(spec.depth.format).linear_half) {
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

class HogelFileWriter::Stream : public RowSink {
 public:
  explicit Stream(HogelFileWriter& writer) : writer_(writer) {}
  const HogelFileWriter& Writer() const { return writer_; }
  void Start(HogelIndex h) {
    hogel = h;
    width = height = rows_given = 0;
  }
  void Begin(int w, int h, int channels) override {
    if (channels != 3) throw std::logic_error("HogelFileWriter: hogel images are RGB");
    width = w;
    height = h;
    const OutputSpec& spec = writer_.spec_;
    // Per-row pages are owned: they wait for the rest of their row. Per-hogel files are encoded
    // into an image the stream keeps, so that no hogel allocates (and page-faults) fresh
    // multi-megabyte buffers.
    if (spec.layout == Layout::kPerRow) colour = EncodedImage{};
    BeginEncode(w, h, spec.encode, &colour);
    if (!spec.pyramid_factors.empty()) {
      const int f = spec.pyramid_factors[0];
      pyramid.Reshape(w / f, h / f, 3);
    }
  }
  void Rows(int y0, const ImageF& band) override {
    const OutputSpec& spec = writer_.spec_;
    if (band.width != width || band.channels != 3 || y0 != rows_given ||
        y0 + band.height > height) {
      throw std::logic_error("HogelFileWriter: rows out of order or outside the image");
    }
    rows_given += band.height;
    EncodeRows(band, y0, width, height, spec.encode, &colour);
    if (!spec.pyramid_factors.empty()) {
      Stopwatch watch;
      ReduceRows(band, y0, spec.pyramid_factors[0], &pyramid);
      pyramid_ns += int64_t(watch.Seconds() * 1e9);
    }
  }

  HogelIndex hogel;
  int width = 0, height = 0, rows_given = 0;
  EncodedImage colour, depth;
  ImageF pyramid;          // the first pyramid level
  int64_t pyramid_ns = 0;  // reducing into it, since the last Finish

 private:
  HogelFileWriter& writer_;
};

HogelFileWriter::HogelFileWriter(OutputSpec spec, const OutputDir& dir, EntryLog* journal)
    : spec_(std::move(spec)), dir_(dir), journal_(journal) {
  for (int i = 0; i < MaxWorkerSlots(); ++i) streams_.push_back(std::make_unique<Stream>(*this));
}

HogelFileWriter::~HogelFileWriter() = default;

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
  const ManifestEntry e =
      Commit(file, rel, row, col0, col1, depth ? FileKind::kDepth : FileKind::kHogelImage);
  if (depth) {
    ++depth_files_;
    depth_bytes_ += e.bytes;
    return;
  }
  ++files_;
  bytes_on_disk_ += e.bytes;
  for (const EncodedImage& p : pages) bytes_uncompressed_ += int64_t(p.bytes.size());
}

void HogelFileWriter::WritePyramid(HogelIndex h, const ImageF& first_level) {
  Stopwatch watch;
  thread_local ImageF levels[2];
  thread_local EncodedImage encoded;
  EncodeSpec spec;  // canonical orientation, 8-bit sRGB RGB, whatever the printer's files are
  const ImageF* level = &first_level;
  for (size_t i = 0; i < spec_.pyramid_factors.size(); ++i) {
    const int f = spec_.pyramid_factors[i];
    if (i > 0) {  // from the level before: f / its factor
      ImageF& reduced = levels[i % 2];
      ReduceImage(*level, f / spec_.pyramid_factors[i - 1], &reduced);
      level = &reduced;
    }
    EncodeInto(*level, spec, &encoded);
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
  if (spec_.depth.enabled)
    WriteOne(DepthFilePath(spec_, {col0, row}), row, col0, col1, depth, true);
  WriteOne(HogelFilePath(spec_, {col0, row}), row, col0, col1, colour, false);
}

void HogelFileWriter::Consume(HogelIndex h, const ImageF& image, const ImageF* depth) {
  // Per thread, since callers of Consume need not have slots; made again when another writer
  // used this thread last.
  thread_local std::unique_ptr<Stream> stream;
  if (!stream || &stream->Writer() != this) stream = std::make_unique<Stream>(*this);
  stream->Start(h);
  stream->Begin(image.width, image.height, image.channels);
  stream->Rows(0, image);
  Finish(*stream, depth);
}

RowSink* HogelFileWriter::BeginRows(HogelIndex h, int slot) {
  Stream& stream = *streams_.at(size_t(slot));
  stream.Start(h);
  return &stream;
}

void HogelFileWriter::EndRows(HogelIndex h, int slot, const ImageF* depth) {
  Stream& stream = *streams_.at(size_t(slot));
  if (!(stream.hogel == h) || stream.height == 0 || stream.rows_given != stream.height) {
    throw std::logic_error("HogelFileWriter: EndRows without every row of that hogel");
  }
  Finish(stream, depth);
}

void HogelFileWriter::Finish(Stream& stream, const ImageF* depth) {
  const HogelIndex h = stream.hogel;
  if (spec_.depth.enabled && !depth) {
    throw std::logic_error("HogelFileWriter: the job records depth but none was given");
  }
  // The pyramid before the printer file: a hogel counts as finished (for --resume) only with all
  // its files, and its printer file is what a reader looks for first.
  if (!spec_.pyramid_factors.empty()) {
    pyramid_ns_ += stream.pyramid_ns;
    stream.pyramid_ns = 0;
    WritePyramid(h, stream.pyramid);
  }
  if (spec_.depth.enabled) {
    EncodeDepthInto(*depth, spec_.encode.orientation, TraitsOf(spec_.depth.format).linear_half,
                    spec_.depth.scale_mm, &stream.depth);
  }
  stream.height = 0;
  if (spec_.layout != Layout::kPerRow) {
    WriteAndRecord(h.row, h.col, h.col + 1, {&stream.colour, 1}, {&stream.depth, 1});
    return;
  }
  const int width = spec_.rect.col1 - spec_.rect.col0;
  Pages pages;
  {
    std::lock_guard<std::mutex> lock(rows_mutex_);
    Pages& row = pending_rows_[h.row];
    row.colour.resize(width);
    row.colour[h.col - spec_.rect.col0] = std::move(stream.colour);
    if (spec_.depth.enabled) {
      row.depth.resize(width);
      row.depth[h.col - spec_.rect.col0] = std::move(stream.depth);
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
