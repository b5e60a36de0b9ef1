#include "preview/hologram.h"

#include <filesystem>
#include <fstream>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "formats/encode.h"
#include "formats/manifest.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string HogelName(HogelIndex h) {
  return "hogel (col " + std::to_string(h.col) + ", row " + std::to_string(h.row) + ")";
}

}  // namespace

PrintedHologram PrintedHologram::Open(const std::string& dir) {
  PrintedHologram p;
  p.dir_ = dir;
  const std::string manifest_path = (fs::path(dir) / kManifestName).string();
  std::ifstream in(manifest_path);
  if (!in) {
    throw InputError(manifest_path, "no manifest: is this the output folder of a finished "
                                    "`hogel run` (an interrupted run has only a journal)?");
  }
  nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
  if (m.is_discarded()) throw InputError(manifest_path, "not valid JSON");
  try {
    const auto& g = m.at("geometry");
    p.grid_ = {g.at("hogel_grid").at(0).get<int>(), g.at("hogel_grid").at(1).get<int>(),
               g.at("hogel_pitch_mm").get<double>()};
    const auto& w = g.at("window");
    p.window_ = {w.at("tan_half_fov").at(0).get<double>(), w.at("tan_half_fov").at(1).get<double>(),
                 w.at("canonical_size_px").at(0).get<int>(), w.at("canonical_size_px").at(1).get<int>()};
    const auto& o = g.at("orientation");
    p.orientation_ = {o.at("flip_x").get<bool>(), o.at("flip_y").get<bool>(),
                      o.at("rotate_deg_clockwise").get<int>()};
    p.file_w_ = g.at("file_size_px").at(0).get<int>();
    p.file_h_ = g.at("file_size_px").at(1).get<int>();
    p.linear_ = m.at("pixels").at("encoding").get<std::string>().rfind("linear", 0) == 0;
    p.method_ = m.value("method", "");
    for (const auto& f : m.at("files")) {
      ManifestEntry e = EntryFromJson(f, manifest_path);
      for (int c = e.col0; c < e.col1; ++c) p.files_[{c, e.row}] = {e.path, c - e.col0};
      fs::path file = fs::path(dir) / e.path;
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) {
        throw InputError(file.string(), HogelName({e.col0, e.row}) + ": the file is missing");
      }
      if (int64_t(fs::file_size(file, ec)) != e.bytes) {
        throw InputError(file.string(), HogelName({e.col0, e.row}) + ": " +
                                            std::to_string(fs::file_size(file, ec)) +
                                            " bytes, the manifest says " +
                                            std::to_string(e.bytes) + " (truncated or replaced)");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest_path, std::string("bad manifest: ") + e.what());
  } catch (const RuntimeError& e) {
    throw InputError(manifest_path, e.what());
  }
  for (int r = 0; r < p.grid_.ny; ++r)
    for (int c = 0; c < p.grid_.nx; ++c)
      if (!p.files_.count({c, r})) {
        throw InputError(manifest_path, "lists no file for " + HogelName({c, r}) + " of the " +
                                            std::to_string(p.grid_.nx) + "x" +
                                            std::to_string(p.grid_.ny) +
                                            " grid (rendered with --hogels?); a preview needs "
                                            "every hogel");
      }
  return p;
}

std::pair<std::string, int> PrintedHologram::FileOf(HogelIndex h) const {
  const auto& [path, page] = files_.at({h.col, h.row});
  return {(fs::path(dir_) / path).string(), page};
}

ImageF PrintedHologram::DecodeHogel(HogelIndex h) const {
  const auto [path, page] = FileOf(h);
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, HogelName(h) + ": cannot decode: " + OIIO::geterror());
  if (page > 0 && !in->seek_subimage(page, 0)) {
    throw InputError(path, HogelName(h) + ": has no page " + std::to_string(page));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width != file_w_ || spec.height != file_h_) {
    throw InputError(path, HogelName(h) + ": is " + std::to_string(spec.width) + "x" +
                               std::to_string(spec.height) + ", the manifest says " +
                               std::to_string(file_w_) + "x" + std::to_string(file_h_));
  }
  const int ch = spec.nchannels;
  // Integer files are sRGB-encoded: decode them through a table, not a pow per sample.
  const bool integer = !linear_ && (spec.format == OIIO::TypeDesc::UINT8 || spec.format == OIIO::TypeDesc::UINT16);
  const bool wide = spec.format == OIIO::TypeDesc::UINT16;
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
  const size_t samples = size_t(spec.width) * spec.height * ch;
  std::vector<float> raw;
  std::vector<uint8_t> codes8;
  std::vector<uint16_t> codes16;
  bool ok;
  // Native integer reads: converting through OIIO's float path costs more than the decode.
  if (integer && wide) {
    codes16.resize(samples);
    ok = in->read_image(page, 0, 0, ch, OIIO::TypeDesc::UINT16, codes16.data());
  } else if (integer) {
    codes8.resize(samples);
    ok = in->read_image(page, 0, 0, ch, OIIO::TypeDesc::UINT8, codes8.data());
  } else {
    raw.resize(samples);
    ok = in->read_image(page, 0, 0, ch, OIIO::TypeDesc::FLOAT, raw.data());
  }
  if (!ok) {
    throw InputError(path, HogelName(h) + ": cannot decode (truncated or corrupt?): " +
                               in->geterror());
  }
  auto value = [&](size_t i) {
    if (!integer) return linear_ ? raw[i] : SrgbToLinear(raw[i]);
    return wide ? lut16[codes16[i]] : lut8[codes8[i]];
  };
  // Back to the canonical orientation, in linear light.
  ImageF out(window_.width, window_.height, 3);
  for (int y = 0; y < file_h_; ++y)
    for (int x = 0; x < file_w_; ++x) {
      int c, r;
      FileToCanonical(orientation_, window_.width, window_.height, x, y, &c, &r);
      const size_t base = (size_t(y) * file_w_ + x) * ch;
      float* d = out.Pixel(c, r);
      for (int k = 0; k < 3; ++k) d[k] = value(base + (ch >= 3 ? k : 0));
    }
  return out;
}

}  // namespace hogel
