#include "formats/hogel_writer.h"

#include "common/hash.h"
#include "printers/file_pattern.h"

namespace hogel {

std::string HogelFilePath(const OutputSpec& spec, HogelIndex h) {
  long long index = (long long)h.row * spec.grid_nx + h.col;
  return ExpandPattern(spec.pattern, h.col, h.row, index, FormatExtension(spec.format));
}

FileTags HogelTags(const OutputSpec& spec, HogelIndex h) {
  FileTags tags;
  tags.software = spec.software;
  tags.fields = {{"job_hash", spec.job_hash},
                 {"hogel_col", std::to_string(h.col)},
                 {"hogel_row", std::to_string(h.row)},
                 {"hogel_index", std::to_string((long long)h.row * spec.grid_nx + h.col)}};
  return tags;
}

HogelFileWriter::HogelFileWriter(OutputSpec spec, const OutputDir& dir, Journal* journal)
    : spec_(std::move(spec)), dir_(dir), journal_(journal) {}

void HogelFileWriter::WriteAndRecord(const std::string& rel, int row, int col0, int col1,
                                     const std::vector<EncodedImage>& pages) {
  PendingFile file = dir_.Create(rel);
  if (spec_.layout != Layout::kPerRow) {
    WriteImage(file, pages[0], spec_.format, spec_.compression, HogelTags(spec_, {col0, row}));
  } else {
    std::vector<FileTags> tags;
    for (int c = col0; c < col1; ++c) tags.push_back(HogelTags(spec_, {c, row}));
    WriteMultiPageTiff(file, pages, spec_.compression, tags);
  }
  ManifestEntry e;
  e.path = rel;
  e.row = row;
  e.col0 = col0;
  e.col1 = col1;
  e.bytes = file.Size();
  e.xxh3 = HashHex(file.Hash());
  file.Commit();
  journal_->Append(e);
  ++files_;
  bytes_on_disk_ += e.bytes;
  for (const EncodedImage& p : pages) bytes_uncompressed_ += int64_t(p.bytes.size());
}

void HogelFileWriter::Consume(HogelIndex h, const ImageF& image) {
  EncodedImage encoded = Encode(image, spec_.encode);
  if (spec_.layout != Layout::kPerRow) {
    const std::string rel = HogelFilePath(spec_, h);
    std::vector<EncodedImage> pages;
    pages.push_back(std::move(encoded));
    WriteAndRecord(rel, h.row, h.col, h.col + 1, pages);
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
  // A row's file is named after its first column, whichever hogel completes it.
  WriteAndRecord(HogelFilePath(spec_, {spec_.rect.col0, h.row}), h.row, spec_.rect.col0,
                 spec_.rect.col1, pages);
}

}  // namespace hogel
