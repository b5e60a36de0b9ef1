// Printer profiles: what a one-step printer expects, read from printers/*.toml. Every field has its
// unit in its name. A profile is plain data with a Check() that lists every problem; LoadPrinter()
// reports them with file:line.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/config.h"
#include "printers/geometry.h"

namespace hogel {

// Applied only when a hogel image is written (printers/geometry.h): first the mirror flips of the
// canonical image, then a clockwise rotation.
struct Orientation {
  bool flip_x = false;  // mirror left-right (column c -> W-1-c)
  bool flip_y = false;  // mirror top-bottom (row r -> H-1-r)
  int rotate_deg = 0;   // clockwise: 0, 90, 180 or 270
  bool operator==(const Orientation&) const = default;
};

enum class PixelFormat { kRgb, kGray };    // kGray: Rec. 709 luminance, one channel
enum class Layout { kPerHogel, kPerRow };  // kPerRow: one multi-page TIFF per hogel row
enum class FileFormat { kTiff, kPng, kExr };
enum class Compression { kNone, kLzw, kDeflate, kZip };

template <>
struct EnumNames<PixelFormat> {
  static constexpr std::array<std::pair<PixelFormat, std::string_view>, 2> kNames{
      {{PixelFormat::kRgb, "rgb"}, {PixelFormat::kGray, "gray"}}};
};
template <>
struct EnumNames<Layout> {
  static constexpr std::array<std::pair<Layout, std::string_view>, 2> kNames{
      {{Layout::kPerHogel, "per_hogel"}, {Layout::kPerRow, "per_row"}}};
};
template <>
struct EnumNames<FileFormat> {
  static constexpr std::array<std::pair<FileFormat, std::string_view>, 3> kNames{
      {{FileFormat::kTiff, "tiff"}, {FileFormat::kPng, "png"}, {FileFormat::kExr, "exr"}}};
};
template <>
struct EnumNames<Compression> {
  static constexpr std::array<std::pair<Compression, std::string_view>, 4> kNames{
      {{Compression::kNone, "none"},
       {Compression::kLzw, "lzw"},
       {Compression::kDeflate, "deflate"},
       {Compression::kZip, "zip"}}};
};

// What a file format holds, from one table (profile.cpp): its file name extension, the
// compressions it supports (the last: lossless and smallest, the default), whether its pixels are
// linear half floats (else sRGB integer codes of 8 or 16 bits; its depth images then hold float
// mm, else 16-bit codes), and whether one file holds many pages (what a per-row printer writes).
// A new format is a value above, its name, a row of this table, and its codec in
// formats/image_files.cpp.
struct FormatTraits {
  FileFormat format;
  std::string_view extension;
  std::vector<Compression> compressions;
  bool linear_half = false;
  bool multipage = false;
};
const FormatTraits& TraitsOf(FileFormat format);
// TraitsOf(format).compressions and .extension.
const std::vector<Compression>& CompressionsFor(FileFormat format);
std::string FormatExtension(FileFormat format);

struct PrinterProfile {
  std::string name;
  std::string description;
  double hogel_pitch_mm = 1.0;  // centre-to-centre hogel spacing, both axes
  int max_hogels_x = 1;         // largest hogel grid the printer can expose
  int max_hogels_y = 1;
  int slm_width_px = 1;  // hogel image size: columns (horizontal directions)
  int slm_height_px = 1;
  double fov_x_deg = 90.0;  // full horizontal field of view of the hogel window, degrees
  double fov_y_deg = 90.0;
  PixelFormat pixel_format = PixelFormat::kRgb;
  int bit_depth = 8;  // 8 or 16 (16 = half float for EXR)
  Orientation orientation;
  Layout layout = Layout::kPerHogel;
  // Relative path of each file; fields {col}, {row}, {index}, {ext}, with optional zero padding as
  // in {row:04}. Per-hogel layouts must name {col} and {row} (or {index}); per-row ones {row}.
  std::string file_pattern = "row_{row:04}/hogel_{row:04}_{col:04}.{ext}";
  FileFormat file_format = FileFormat::kTiff;
  Compression compression =
      Compression::kLzw;  // tiff: none|lzw|deflate; png: deflate; exr: none|zip

  // Every problem as (key, message); empty when the profile is usable.
  std::vector<std::pair<std::string, std::string>> Check() const;
  bool operator==(const PrinterProfile&) const = default;
};

// The printer's canonical window: its field of view over its SLM's pixels.
Window PrinterWindow(const PrinterProfile& p);

// Reads a profile from a TOML table (a file's root or a job's inline [printer]); problems go to the
// table's diagnostics. Does not call ReportUnused().
PrinterProfile ReadPrinter(ConfigTable& table);
// Reads and checks a profile file; throws InputError listing every problem with file:line.
PrinterProfile LoadPrinter(const std::string& path);
// A profile as TOML text that ReadPrinter() reads back to an equal profile.
std::string PrinterToToml(const PrinterProfile& profile);
// The profile's keys, added to a TOML table (a job's inline [printer]).
void AddPrinterToToml(const PrinterProfile& profile, toml::table* table);

// Where profiles named by name are looked for, in order: the folders of HOGEL_PRINTER_PATH
// (':'-separated), PREFIX/share/hogel/printers next to the binary (PREFIX/bin/hogel), and — for
// programs run from the build tree only — the source tree's printers/.
std::vector<std::string> PrinterSearchPath();
// Resolves a job's `printer = "..."`: an existing path (relative to `base_dir`; anything with a
// '/' or ending in .toml), or NAME.toml in the first folder of PrinterSearchPath() that has it.
// Returns "" when nothing matches.
std::string FindPrinterFile(const std::string& name_or_path, const std::string& base_dir);
// Names of the profiles found along PrinterSearchPath().
std::vector<std::string> ShippedPrinters();

}  // namespace hogel
