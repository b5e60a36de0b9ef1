#include "preview/hologram.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/file_io.h"
#include "common/hash.h"
#include "formats/encode.h"
#include "formats/image_files.h"
#include "formats/manifest.h"
#include "formats/pyramid.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string HogelName(HogelIndex h) {
  return "hogel (col " + std::to_string(h.col) + ", row " + std::to_string(h.row) + ")";
}

}  // namespace

PrintedHologram PrintedHologram::Open(const std::string& dir, bool verify, bool allow_missing) {
  const std::string manifest_path = (fs::path(dir) / kManifestName).string();
  if (!fs::exists(manifest_path)) {
    throw InputError(manifest_path,
                     "no manifest: is this the output folder of a finished "
                     "`hogel run` (an interrupted run has only a journal)?");
  }
  PrintedHologram p = FromManifest(
      dir, ReadInputFile(manifest_path, kMaxManifestFileBytes, "manifest"), verify, allow_missing);
  p.CheckFiles();
  return p;
}

PrintedHologram PrintedHologram::FromManifest(const std::string& dir, const std::string& text,
                                              bool verify, bool allow_missing) {
  PrintedHologram p;
  p.dir_ = dir;
  p.verify_ = verify;
  const std::string manifest_path = (fs::path(dir) / kManifestName).string();
  Manifest m;
  try {
    m = ReadManifest(text, manifest_path);
  } catch (const RuntimeError& e) {
    throw InputError(manifest_path, e.what());
  }
  const ManifestHeader& h = m.header;
  p.grid_ = {h.grid_nx, h.grid_ny, h.hogel_pitch_mm};
  p.layout_ = {h.window, h.orientation, h.FileWidth(), h.FileHeight(), h.Linear(), h.bit_depth};
  p.method_ = h.method;
  if (h.pyramid) {
    p.pyramid_factors_ = h.pyramid->factors;
    p.scene_depth_mm_ = h.pyramid->scene_depth_mm;
  }
  for (const ManifestEntry& e : m.entries) {
    if (e.kind == FileKind::kHogelImage) {
      for (int c = e.col0; c < e.col1; ++c)
        p.files_[{c, e.row}] = {e.path, c - e.col0, e.bytes, e.xxh3};
    } else if (e.kind == FileKind::kPyramid) {
      for (int f : p.pyramid_factors_) {  // ReadManifest checked it is one of them
        if (e.path == PyramidPath(f, {e.col0, e.row}))
          p.pyramid_[{e.col0, e.row, f}] = {e.path, 0, e.bytes, e.xxh3};
      }
    }
  }
  for (int r = 0; r < p.grid_.ny; ++r)
    for (int c = 0; c < p.grid_.nx; ++c)
      if (!p.files_.count({c, r})) {
        if (allow_missing) {
          p.missing_.push_back({c, r});
          continue;
        }
        throw InputError(manifest_path,
                         "lists no file for " + HogelName({c, r}) + " of the " +
                             std::to_string(p.grid_.nx) + "x" + std::to_string(p.grid_.ny) +
                             " grid (a partial merge?); preview with --allow-missing "
                             "to show the missing hogels dark");
      }
  return p;
}

void PrintedHologram::CheckFiles() const {
  std::string last;
  for (const auto& [hogel, f] : files_) {
    if (f.path == last) continue;
    last = f.path;
    const fs::path file = fs::path(dir_) / f.path;
    const HogelIndex h{hogel.first, hogel.second};
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      throw InputError(file.string(), HogelName(h) + ": the file is missing");
    }
    if (int64_t(fs::file_size(file, ec)) != f.bytes) {
      throw InputError(file.string(), HogelName(h) + ": " +
                                          std::to_string(fs::file_size(file, ec)) +
                                          " bytes, the manifest says " + std::to_string(f.bytes) +
                                          " (truncated or replaced)");
    }
  }
}

// Reads page `page` of an opened hogel file back to the canonical image in linear light.
struct HologramDecoder {
  // False when the file is not a TIFF of the kind hogel writes or not of the manifest's size
  // (then OpenImageIO decodes it, or says what is wrong).
  static bool DecodeTiff(const PrintedHologram::Layout& layout, const std::string& bytes,
                         const std::string& path, HogelIndex h, DecodedHogel* out) {
    TiffImageInfo info;
    try {
      if (!ReadTiffFromMemory(bytes, layout.file_w, layout.file_h, &info, &out->codes8_,
                              &out->codes16_)) {
        return false;
      }
    } catch (const RuntimeError& e) {
      throw InputError(path, HogelName(h) + ": cannot decode (truncated or corrupt?): " + e.what());
    }
    Prepare(layout, info.channels, out);
    out->kind_ = info.bits == 16 ? DecodedHogel::Kind::kCodes16 : DecodedHogel::Kind::kCodes8;
    return true;
  }

  // DecodeTiff, for files that must hold 8-bit RGB (the preview pyramid).
  static bool DecodeRgb8Tiff(const PrintedHologram::Layout& layout, const std::string& bytes,
                             const std::string& path, HogelIndex h, DecodedHogel* out) {
    return DecodeTiff(layout, bytes, path, h, out) && out->channels_ == 3 &&
           out->kind_ == DecodedHogel::Kind::kCodes8;
  }

  // The orientation, sizes and tables of a decode.
  static void Prepare(const PrintedHologram::Layout& layout, int channels, DecodedHogel* out) {
    static const std::vector<float> lut8 = [] {
      std::vector<float> t(256);
      for (int i = 0; i < 256; ++i) t[i] = SrgbToLinear(i / 255.0f);
      return t;
    }();
    static const std::vector<float> lut16 = [] {
      std::vector<float> t(65536);
      for (int i = 0; i < 65536; ++i) t[i] = SrgbToLinear(i / 65535.0f);
      return t;
    }();
    out->orientation_ = layout.orientation;
    out->canonical_w_ = layout.window.width;
    out->canonical_h_ = layout.window.height;
    out->file_w_ = layout.file_w;
    out->channels_ = channels;
    out->lut8_ = &lut8;
    out->lut16_ = &lut16;
  }

  static void Decode(const PrintedHologram::Layout& layout, OIIO::ImageInput* in,
                     const std::string& path, int page, HogelIndex h, DecodedHogel* out) {
    if (page > 0 && !in->seek_subimage(page, 0)) {
      throw InputError(path, HogelName(h) + ": has no page " + std::to_string(page));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != layout.file_w || spec.height != layout.file_h) {
      throw InputError(path, HogelName(h) + ": is " + std::to_string(spec.width) + "x" +
                                 std::to_string(spec.height) + ", the manifest says " +
                                 std::to_string(layout.file_w) + "x" +
                                 std::to_string(layout.file_h));
    }
    const int ch = spec.nchannels;
    // Integer files are sRGB-encoded: decoded through a table, not a pow per sample.
    const bool integer = !layout.linear && (spec.format == OIIO::TypeDesc::UINT8 ||
                                            spec.format == OIIO::TypeDesc::UINT16);
    const bool wide = spec.format == OIIO::TypeDesc::UINT16;
    const size_t samples = size_t(spec.width) * spec.height * ch;
    Prepare(layout, ch, out);
    bool ok;
    // Native integer reads (converting through OIIO's float path costs more than the decode),
    // into buffers kept from the last decode.
    if (integer && wide) {
      out->kind_ = DecodedHogel::Kind::kCodes16;
      out->codes16_.resize(samples);
      ok = in->read_image(page, 0, 0, ch, OIIO::TypeDesc::UINT16, out->codes16_.data());
    } else if (integer) {
      out->kind_ = DecodedHogel::Kind::kCodes8;
      out->codes8_.resize(samples);
      ok = in->read_image(page, 0, 0, ch, OIIO::TypeDesc::UINT8, out->codes8_.data());
    } else {
      out->kind_ = layout.linear ? DecodedHogel::Kind::kLinear : DecodedHogel::Kind::kSrgbFloat;
      out->raw_.resize(samples);
      ok = in->read_image(page, 0, 0, ch, OIIO::TypeDesc::FLOAT, out->raw_.data());
    }
    if (!ok) {
      throw InputError(path,
                       HogelName(h) + ": cannot decode (truncated or corrupt?): " + in->geterror());
    }
  }
};

namespace {

// Every pixel of a decoded hogel, back to the canonical orientation in linear light.
ImageF ToCanonical(const DecodedHogel& d) {
  ImageF out(d.CanonicalWidth(), d.CanonicalHeight(), 3);
  for (int r = 0; r < out.height; ++r)
    for (int c = 0; c < out.width; ++c) d.Linear(c, r, out.Pixel(c, r));
  return out;
}

}  // namespace

std::pair<std::string, int> PrintedHologram::FileOf(HogelIndex h) const {
  const File& f = files_.at({h.col, h.row});
  return {(fs::path(dir_) / f.path).string(), f.page};
}

ImageF PrintedHologram::DecodeHogel(HogelIndex h) const {
  DecodedHogel d;
  DecodeHogelInto(h, &d);
  return ToCanonical(d);
}

void PrintedHologram::DecodeHogelInto(HogelIndex h, DecodedHogel* out) const {
  const auto [path, page] = FileOf(h);
  const File& f = files_.at({h.col, h.row});
  // The bytes the manifest describes, checked before a decoder sees them: a file altered without
  // changing its size decodes to a plausible image, so only the checksum can tell. A one-hogel
  // file is read once and decoded from memory; a multi-page row file is verified once.
  const bool shared = f.page > 0 || (files_.count({h.col + 1, h.row}) &&
                                     files_.at({h.col + 1, h.row}).path == f.path);
  std::string bytes;
  if (!shared) bytes = ReadListed(path, f, h, "hogel file");
  if (verify_) {
    bool known;
    {
      std::lock_guard<std::mutex> lock(verified_->mutex);
      known = verified_->paths.count(f.path) > 0;
    }
    if (!known) {
      CheckSum(path, f, h, HashHex(shared ? HashFile(path) : Hash64(bytes)),
               "the file was altered; preview with --no-verify to look anyway");
      if (shared) {
        std::lock_guard<std::mutex> lock(verified_->mutex);
        verified_->paths.insert(f.path);
      }
    }
  }
  if (!shared) return DecodeBytesInto(bytes, path, page, h, out);
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, HogelName(h) + ": cannot decode: " + OIIO::geterror());
  HologramDecoder::Decode(layout_, in.get(), path, page, h, out);
}

bool PrintedHologram::DecodePyramidInto(HogelIndex h, int factor, DecodedHogel* out,
                                        std::string* why) const {
  const auto it = pyramid_.find({h.col, h.row, factor});
  if (it == pyramid_.end()) {
    *why = HogelName(h) + ": the manifest lists no 1/" + std::to_string(factor) + " pyramid level";
    return false;
  }
  const File& f = it->second;
  const std::string path = (fs::path(dir_) / f.path).string();
  Layout level;  // canonical orientation, 8-bit sRGB
  level.window = {layout_.window.tan_half_x, layout_.window.tan_half_y,
                  layout_.window.width / factor, layout_.window.height / factor};
  level.file_w = level.window.width;
  level.file_h = level.window.height;
  try {
    const std::string bytes = ReadListed(path, f, h, "pyramid file");
    if (verify_) CheckSum(path, f, h, HashHex(Hash64(bytes)), "altered");
    if (!HologramDecoder::DecodeRgb8Tiff(level, bytes, path, h, out)) {
      *why = path + ": not an 8-bit RGB TIFF of " + std::to_string(level.file_w) + "x" +
             std::to_string(level.file_h);
      return false;
    }
  } catch (const InputError& e) {
    *why = e.what();
    return false;
  }
  return true;
}

std::string PrintedHologram::ReadListed(const std::string& path, const File& f, HogelIndex h,
                                        const char* kind) const {
  std::string bytes;
  try {
    bytes = ReadInputFile(path, f.bytes, kind);
  } catch (const InputError&) {
    throw InputError(path, HogelName(h) + ": cannot read the file, or it is larger than the " +
                               std::to_string(f.bytes) + " bytes the manifest says");
  }
  if (int64_t(bytes.size()) != f.bytes) {
    throw InputError(path, HogelName(h) + ": " + std::to_string(bytes.size()) +
                               " bytes, the manifest says " + std::to_string(f.bytes) +
                               " (truncated or replaced)");
  }
  return bytes;
}

void PrintedHologram::CheckSum(const std::string& path, const File& f, HogelIndex h,
                               const std::string& sum, const char* hint) {
  if (sum != f.xxh3) {
    throw InputError(path, HogelName(h) + ": checksum " + sum + " differs from the manifest's " +
                               f.xxh3 + " (" + hint + ")");
  }
}

ImageF PrintedHologram::DecodeBytes(const std::string& bytes, const std::string& path, int page,
                                    HogelIndex h) const {
  DecodedHogel d;
  DecodeBytesInto(bytes, path, page, h, &d);
  return ToCanonical(d);
}

void PrintedHologram::DecodeBytesInto(const std::string& bytes, const std::string& path, int page,
                                      HogelIndex h, DecodedHogel* out) const {
  if (const std::string problem = ImageBytesProblem(bytes); !problem.empty()) {
    throw InputError(path, HogelName(h) + ": cannot decode: " + problem);
  }
  // A TIFF as hogel writes it: libtiff straight from the bytes (through OpenImageIO, libtiff
  // copied and zero-filled each strip, which took longer than decoding it).
  const bool tiff = page == 0 && !layout_.linear && bytes.size() >= 4 &&
                    (bytes.compare(0, 4, "II*\0", 4) == 0 || bytes.compare(0, 4, "MM\0*", 4) == 0);
  if (tiff && HologramDecoder::DecodeTiff(layout_, bytes, path, h, out)) return;
  OIIO::Filesystem::IOMemReader memory(bytes.data(), bytes.size());
  OIIO::ImageSpec config;
  auto in = OIIO::ImageInput::open(path, &config, &memory);
  if (!in) throw InputError(path, HogelName(h) + ": cannot decode: " + OIIO::geterror());
  HologramDecoder::Decode(layout_, in.get(), path, page, h, out);
}

}  // namespace hogel
