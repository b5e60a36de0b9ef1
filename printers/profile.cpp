#include "printers/profile.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <toml++/toml.h>

#include "common/text.h"
#include "common/toml_text.h"
#include "printers/file_pattern.h"

namespace hogel {
namespace {

constexpr double kMaxPitchMm = 100.0;
constexpr int64_t kMaxHogelsPerAxis = 100000;
constexpr int64_t kMaxSlmPx = 16384;

std::string Num(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  std::string s = out.str();
  if (s.find_first_of(".eE") == std::string::npos && s.find("inf") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

const FormatTraits& TraitsOf(FileFormat format) {
  static const FormatTraits kFormats[] = {
      {FileFormat::kTiff,
       "tif",
       {Compression::kNone, Compression::kLzw, Compression::kDeflate},
       /*linear_half=*/false,
       /*multipage=*/true},
      {FileFormat::kPng, "png", {Compression::kDeflate}, false, false},
      {FileFormat::kExr, "exr", {Compression::kNone, Compression::kZip}, true, false}};
  for (const FormatTraits& t : kFormats) {
    if (t.format == format) return t;
  }
  return kFormats[0];
}

const std::vector<Compression>& CompressionsFor(FileFormat format) {
  return TraitsOf(format).compressions;
}

std::string FormatExtension(FileFormat format) {
  return std::string(TraitsOf(format).extension);
}

std::vector<std::pair<std::string, std::string>> PrinterProfile::Check() const {
  std::vector<std::pair<std::string, std::string>> issues;
  auto bad = [&](std::string key, std::string message) {
    issues.emplace_back(std::move(key), std::move(message));
  };
  if (name.empty()) bad("name", "is missing or empty; every profile needs a name");
  if (!(hogel_pitch_mm > 0 && hogel_pitch_mm <= kMaxPitchMm)) {
    bad("hogel_pitch_mm", "is " + Num(hogel_pitch_mm) + "; expected a pitch in (0, 100] mm");
  }
  if (max_hogels_x < 1 || max_hogels_y < 1) bad("max_hogels", "must be at least [1, 1]");
  if (slm_width_px < 1 || slm_height_px < 1 || slm_width_px > kMaxSlmPx ||
      slm_height_px > kMaxSlmPx) {
    bad("slm_resolution_px", "must lie in [1, 16384] on both axes");
  }
  for (double fov : {fov_x_deg, fov_y_deg}) {
    if (!(fov > 0 && fov < 180)) {
      bad("fov_deg", "is " + Num(fov) + " degrees; expected a field of view in (0, 180)");
      break;
    }
  }
  if (bit_depth != 8 && bit_depth != 16) bad("bit_depth", "must be 8 or 16");
  int r = orientation.rotate_deg;
  if (r != 0 && r != 90 && r != 180 && r != 270) {
    bad("orientation.rotate_deg", "is " + std::to_string(r) + "; expected 0, 90, 180 or 270");
  }
  const std::vector<Compression>& valid = CompressionsFor(file_format);
  if (std::find(valid.begin(), valid.end(), compression) == valid.end()) {
    std::string names;
    for (Compression c : valid) names += (names.empty() ? "" : ", ") + std::string(Name(c));
    bad("files.compression", "is \"" + std::string(Name(compression)) + "\", which " +
                                 std::string(Name(file_format)) +
                                 " files do not support; expected one of " + names);
  }
  if (TraitsOf(file_format).linear_half && bit_depth != 16) {
    bad("bit_depth", "must be 16 for " + NameOf(file_format) + " files (half float)");
  }
  if (layout == Layout::kPerRow && !TraitsOf(file_format).multipage) {
    bad("files.layout", "\"per_row\" writes multi-page TIFF files; it needs format = \"tiff\"");
  }
  PatternFields fields;
  std::string pattern_error = ParsePattern(file_pattern, &fields);
  if (!pattern_error.empty()) {
    bad("files.pattern", "\"" + ShortValue(file_pattern) + "\" " + pattern_error);
  } else if (layout == Layout::kPerRow && !fields.has_row) {
    bad("files.pattern", "must name {row} for the per_row layout (one file per hogel row)");
  } else if (layout == Layout::kPerHogel && !(fields.has_col && fields.has_row) &&
             !fields.has_index) {
    bad("files.pattern",
        "must name {col} and {row}, or {index}, so that every hogel gets its "
        "own file");
  }
  return issues;
}

PrinterProfile ReadPrinter(ConfigTable& t) {
  PrinterProfile p;
  p.name = t.String("name", "");
  p.description = t.String("description", "");
  p.hogel_pitch_mm =
      t.Number("hogel_pitch_mm", p.hogel_pitch_mm, -1e300, 1e300);  // Check() ranges it
  if (!t.Has("hogel_pitch_mm")) t.Error("hogel_pitch_mm", "is missing; expected the pitch in mm");
  auto max = t.Integers("max_hogels", {1, 1}, 2, 1, kMaxHogelsPerAxis);
  p.max_hogels_x = int(max[0]);
  p.max_hogels_y = int(max[1]);
  auto slm = t.Integers("slm_resolution_px", {1, 1}, 2, 1, kMaxSlmPx);
  if (!t.Has("slm_resolution_px")) t.Error("slm_resolution_px", "is missing; expected [W, H]");
  p.slm_width_px = int(slm[0]);
  p.slm_height_px = int(slm[1]);
  auto fov = t.Numbers("fov_deg", {90, 90}, 2, -1e9, 1e9);
  if (!t.Has("fov_deg")) t.Error("fov_deg", "is missing; expected [horizontal, vertical] degrees");
  p.fov_x_deg = fov[0];
  p.fov_y_deg = fov[1];
  p.pixel_format = t.Enum("pixel_format", p.pixel_format);
  p.bit_depth = int(t.Integer("bit_depth", p.bit_depth, 1, 64));
  if (auto o = t.Table("orientation")) {
    p.orientation.flip_x = o->Bool("flip_x", false);
    p.orientation.flip_y = o->Bool("flip_y", false);
    p.orientation.rotate_deg = int(o->Integer("rotate_deg", 0, -360, 360));
  }
  if (auto f = t.Table("files")) {
    p.layout = f->Enum("layout", p.layout);
    p.file_pattern = f->String("pattern", p.file_pattern);
    p.file_format = f->Enum("format", p.file_format);
    p.compression = f->Enum("compression", p.compression);
  }
  for (const auto& [key, message] : p.Check()) t.Error(key, message);
  return p;
}

Window PrinterWindow(const PrinterProfile& p) {
  return Window::FromFov(p.fov_x_deg, p.fov_y_deg, p.slm_width_px, p.slm_height_px);
}

PrinterProfile LoadPrinter(const std::string& path) {
  Diagnostics diags;
  std::optional<ConfigTable> table = ConfigTable::ParseFile(path, &diags);
  PrinterProfile profile;
  if (table) {
    profile = ReadPrinter(*table);
    table->ReportUnused();
  }
  diags.ThrowIfAny();
  return profile;
}

void AddPrinterToToml(const PrinterProfile& p, toml::table* out) {
  out->insert("name", p.name);
  if (!p.description.empty()) out->insert("description", p.description);
  out->insert("hogel_pitch_mm", p.hogel_pitch_mm);
  out->insert("max_hogels", toml::array{int64_t(p.max_hogels_x), int64_t(p.max_hogels_y)});
  out->insert("slm_resolution_px", toml::array{int64_t(p.slm_width_px), int64_t(p.slm_height_px)});
  out->insert("fov_deg", toml::array{p.fov_x_deg, p.fov_y_deg});
  out->insert("pixel_format", std::string(Name(p.pixel_format)));
  out->insert("bit_depth", int64_t(p.bit_depth));
  out->insert("orientation", toml::table{{"flip_x", p.orientation.flip_x},
                                         {"flip_y", p.orientation.flip_y},
                                         {"rotate_deg", int64_t(p.orientation.rotate_deg)}});
  out->insert("files", toml::table{{"layout", std::string(Name(p.layout))},
                                   {"pattern", p.file_pattern},
                                   {"format", std::string(Name(p.file_format))},
                                   {"compression", std::string(Name(p.compression))}});
}

std::string PrinterToToml(const PrinterProfile& p) {
  toml::table t;
  AddPrinterToToml(p, &t);
  return FormatToml(t);
}

std::vector<std::string> PrinterSearchPath() {
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  // 1. HOGEL_PRINTER_PATH, folders separated by ':'.
  if (const char* env = std::getenv("HOGEL_PRINTER_PATH")) {
    std::string list = env;
    size_t start = 0;
    while (start <= list.size()) {
      size_t colon = list.find(':', start);
      if (colon == std::string::npos) colon = list.size();
      if (colon > start) dirs.push_back(list.substr(start, colon - start));
      start = colon + 1;
    }
  }
  // 2. Next to the installed binary: PREFIX/bin/hogel -> PREFIX/share/hogel/printers.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    dirs.push_back((exe.parent_path().parent_path() / "share" / "hogel" / "printers").string());
  // 3. The source tree, for programs run from the build tree (tests, a developer's build/bin):
  //    an installed binary never looks there.
  const std::string build_dir = HOGEL_BUILD_DIR;
  if (!ec && exe.string().compare(0, build_dir.size() + 1, build_dir + "/") == 0) {
    dirs.push_back((fs::path(HOGEL_SOURCE_DIR) / "printers").string());
  }
  return dirs;
}

std::string FindPrinterFile(const std::string& name_or_path, const std::string& base_dir) {
  namespace fs = std::filesystem;
  bool looks_like_path =
      name_or_path.find('/') != std::string::npos || fs::path(name_or_path).extension() == ".toml";
  std::error_code ec;
  if (looks_like_path) {
    fs::path p(name_or_path);
    if (p.is_relative()) p = fs::path(base_dir) / p;
    return fs::exists(p, ec) ? p.lexically_normal().string() : "";
  }
  for (const std::string& dir : PrinterSearchPath()) {
    const fs::path shipped = fs::path(dir) / (name_or_path + ".toml");
    if (fs::is_regular_file(shipped, ec)) return shipped.string();
  }
  return "";
}

std::vector<std::string> ShippedPrinters() {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::error_code ec;
  for (const std::string& dir : PrinterSearchPath()) {
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

}  // namespace hogel
