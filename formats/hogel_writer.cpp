#include "formats/hogel_writer.h"

#include <filesystem>

#include "common/hash.h"
#include "common/stats.h"
#include "formats/image_files.h"
#include "printers/file_pattern.h"

namespace hogel {

std::string HogelFilePath(const OutputSpec& spec, HogelIndex h) {
  long long index = (long long)h.row * spec.grid_nx + h.col;
  return ExpandPattern(spec.pattern, h.col, h.row, index, FormatExtension(spec.format));
}

HogelFileWriter::HogelFileWriter(OutputSpec spec, Journal* journal)
    : spec_(std::move(spec)), journal_(journal) {}

void HogelFileWriter::WriteAndRecord(const std::string& rel, int row, int col0, int col1,
                                     const std::vector<EncodedImage>& pages) {
  const std::string path = (std::filesystem::path(spec_.dir) / rel).string();
  if (pages.size() == 1 && spec_.layout != "per_row") {
    WriteImageFile(path, pages[0], spec_.format, spec_.compression);
  } else {
    WriteMultiPageTiff(path, pages, spec_.compression);
  }
  ManifestEntry e;
  e.path = rel;
  e.row = row;
  e.col0 = col0;
  e.col1 = col1;
  e.bytes = int64_t(std::filesystem::file_size(path));
  e.xxh3 = HashHex(HashFile(path));
  journal_->Append(e);
  ++files_;
  bytes_on_disk_ += e.bytes;
  for (const EncodedImage& p : pages) bytes_uncompressed_ += int64_t(p.bytes.size());
}

void HogelFileWriter::Consume(HogelIndex h, const ImageF& image) {
  EncodedImage encoded = Encode(image, spec_.encode);
  const std::string rel = HogelFilePath(spec_, h);
  if (spec_.layout != "per_row") {
    WriteAndRecord(rel, h.row, h.col, h.col + 1, {std::move(encoded)});
    return;
  }
  const int width = spec_.rect.col1 - spec_.rect.col0;
  std::vector<EncodedImage> pages;
  {
    std::lock_guard<std::mutex> lock(rows_mutex_);
    auto& row = pending_rows_[h.row];
    row.resize(width);
    row[h.col - spec_.rect.col0] = std::move(encoded);
    if (++pending_count_[h.row] < width) return;
    pages = std::move(row);
    pending_rows_.erase(h.row);
    pending_count_.erase(h.row);
  }
  WriteAndRecord(rel, h.row, spec_.rect.col0, spec_.rect.col1, pages);
}

}  // namespace hogel
