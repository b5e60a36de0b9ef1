// What a manifest says about its files, beside their list: the geometry that turns a pixel of a
// file into a ray, how the pixels are encoded and named, which optional parts the folder holds,
// and what wrote it. One typed header with one writer (HeaderToJson) and one reader
// (HeaderFromJson) that every consumer uses — the runner and merge write it, verify, merge, the
// shards' journals and the preview read it — in the manner of OpenImageIO's ImageSpec.
//
// Manifest versions: 2 had no file pattern; 3 (this one) records it, so that readers check every
// listed path against the hogel it claims to hold. Both are read.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_kinds.h"
#include "formats/output_layout.h"
#include "printers/geometry.h"
#include "printers/profile.h"

namespace hogel {

inline constexpr int kManifestVersion = 3;

struct ManifestHeader {
  // What wrote the files.
  struct Provenance {
    std::string job_hash;       // formats the job and its inputs (jobs/job.h JobHash)
    std::string hogel_version;  // the build
    bool operator==(const Provenance&) const = default;
  };
  Provenance provenance;
  std::vector<std::string> warnings;  // what the run let pass (a texture it could not use, ...)
  std::string printer;                // the profile's name
  MethodKind method = MethodKind::kTwoPlane;

  // Geometry (the hologram frame, mm; docs/ and the manifest's own text explain it).
  int grid_nx = 1, grid_ny = 1;
  double hogel_pitch_mm = 1;
  double fov_x_deg = 90, fov_y_deg = 90;
  Window window;  // the canonical image: its extent in window coordinates and W x H
  Orientation orientation;

  // Pixels and names.
  FileFormat format = FileFormat::kTiff;
  PixelFormat channels = PixelFormat::kRgb;
  int bit_depth = 8;
  Compression compression = Compression::kLzw;
  Layout layout = Layout::kPerHogel;
  std::string pattern;  // the printer's file pattern; "" when read from a version-2 manifest

  // Optional parts.
  struct Depth {
    FileFormat format = FileFormat::kExr;
    double scale_mm = 0;  // 16-bit codes: mm per code (formats/encode.h); unused for exr
    bool operator==(const Depth&) const = default;
  };
  std::optional<Depth> depth;
  struct Pyramid {
    std::vector<int> factors;   // formats/pyramid.h, finest first
    double scene_depth_mm = 0;  // the largest |z| of the scene's box (the preview's level rule)
    bool operator==(const Pyramid&) const = default;
  };
  std::optional<Pyramid> pyramid;
  bool lightfield = false;  // a kept DPP light field under lightfield/

  // The file size: the canonical size, swapped by a quarter turn.
  int FileWidth() const;
  int FileHeight() const;
  // Linear half floats (EXR), or sRGB integers (printers/profile.h FormatTraits).
  bool Linear() const { return TraitsOf(format).linear_half; }
  // How the printer and depth files are named (needs the pattern).
  FileNaming Naming() const;
  bool operator==(const ManifestHeader&) const = default;
};

// The header's part of manifest.json (everything but the file lists and the coverage).
nlohmann::json HeaderToJson(const ManifestHeader& header);
// Reads it back, checking every value against what it can be and against the others (the file
// size against the canonical size and orientation, pyramid factors against the size). Throws
// InputError(where, "bad manifest: ...").
ManifestHeader HeaderFromJson(const nlohmann::json& j, const std::string& where);

}  // namespace hogel
