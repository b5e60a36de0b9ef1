#include "formats/manifest_header.h"

#include <cmath>
#include <type_traits>

#include "common/error.h"
#include "formats/encode.h"

namespace hogel {
namespace {

bool QuarterTurn(const Orientation& o) {
  return o.rotate_deg == 90 || o.rotate_deg == 270;
}

nlohmann::json GeometryJson(const ManifestHeader& h) {
  const Window& w = h.window;
  return {
      {"frame", "millimetres; plate z = 0 centred on the origin; viewer at +z; x right, y up"},
      {"hogel_pitch_mm", h.hogel_pitch_mm},
      {"hogel_grid", {h.grid_nx, h.grid_ny}},
      {"hogel_center_mm", "x = (col + 0.5 - nx/2) * pitch, y = (ny/2 - row - 0.5) * pitch, z = 0"},
      {"window",
       {{"fov_deg", {h.fov_x_deg, h.fov_y_deg}},
        {"tan_half_fov", {w.tan_half_x, w.tan_half_y}},
        {"canonical_size_px", {w.width, w.height}},
        {"pixel_direction",
         "canonical pixel (c, r) holds the light leaving the hogel along direction "
         "normalize(tx, ty, 1) with tx = -tan_half_x + (c + 0.5) * 2 tan_half_x / W, "
         "ty = tan_half_y - (r + 0.5) * 2 tan_half_y / H"}}},
      {"orientation",
       {{"flip_x", h.orientation.flip_x},
        {"flip_y", h.orientation.flip_y},
        {"rotate_deg_clockwise", h.orientation.rotate_deg},
        {"order", "canonical image mirrored (flip_x, flip_y), then rotated clockwise"}}},
      {"file_size_px", {h.FileWidth(), h.FileHeight()}}};
}

nlohmann::json DepthJson(const ManifestHeader::Depth& d) {
  nlohmann::json depth = {
      {"files", std::string(kDepthDir) + "/ + the printer's file pattern"},
      {"format", NameOf(d.format)},
      {"meaning",
       "per canonical pixel, oriented like the colour files: the distance in mm "
       "along the pixel's line from its hogel's centre on the plate to the surface "
       "it meets, positive behind the plate (z = -depth * direction.z); direct: the "
       "nearest of the pixel's sub-samples; 2pp and dpp: the traced sample nearest "
       "to the pixel's direction, or the pixel's own line where the depth filter "
       "traced it"}};
  if (TraitsOf(d.format).linear_half) {
    depth["channel"] = "Z";
    depth["encoding"] = "32-bit float, mm; +inf where the line meets nothing";
  } else {
    depth["encoding"] =
        "16-bit unsigned: mm = (value - zero_code) * scale_mm; 0 where the line "
        "meets nothing";
    depth["zero_code"] = kDepthZeroCode;
    depth["scale_mm"] = d.scale_mm;
  }
  return depth;
}

// A number of `v` in [lo, hi] (an integer when T is), or InputError naming `what`.
template <typename T>
T Bounded(const nlohmann::json& v, T lo, T hi, const std::string& what, const std::string& where) {
  if (!v.is_number()) throw InputError(where, "bad manifest: " + what + " is not a number");
  const double x = v.get<double>();
  if (!(x >= double(lo) && x <= double(hi)) || (std::is_integral_v<T> && x != std::floor(x))) {
    throw InputError(where, "bad manifest: " + what + " is " + v.dump().substr(0, 40) +
                                "; expected " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  return T(x);
}

template <typename E>
E Named(const nlohmann::json& v, const std::string& what, const std::string& where) {
  const std::optional<E> e = v.is_string() ? FromName<E>(v.get<std::string>()) : std::nullopt;
  if (!e) {
    std::string names;
    for (const std::string& n : AllNames<E>()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(where, "bad manifest: " + what + " is " + v.dump().substr(0, 40) +
                                "; expected one of " + names);
  }
  return *e;
}

void ReadGeometry(const nlohmann::json& g, const std::string& where, ManifestHeader* h) {
  h->grid_nx = Bounded<int>(g.at("hogel_grid").at(0), 1, 100000, "hogel_grid[0]", where);
  h->grid_ny = Bounded<int>(g.at("hogel_grid").at(1), 1, 100000, "hogel_grid[1]", where);
  h->hogel_pitch_mm = Bounded<double>(g.at("hogel_pitch_mm"), 1e-6, 1e3, "hogel_pitch_mm", where);
  const auto& w = g.at("window");
  h->fov_x_deg = Bounded<double>(w.at("fov_deg").at(0), 1e-6, 179.999, "fov_deg[0]", where);
  h->fov_y_deg = Bounded<double>(w.at("fov_deg").at(1), 1e-6, 179.999, "fov_deg[1]", where);
  h->window = {
      Bounded<double>(w.at("tan_half_fov").at(0), 1e-9, 1e9, "tan_half_fov[0]", where),
      Bounded<double>(w.at("tan_half_fov").at(1), 1e-9, 1e9, "tan_half_fov[1]", where),
      Bounded<int>(w.at("canonical_size_px").at(0), 1, 16384, "canonical_size_px[0]", where),
      Bounded<int>(w.at("canonical_size_px").at(1), 1, 16384, "canonical_size_px[1]", where)};
  const auto& o = g.at("orientation");
  h->orientation = {
      o.at("flip_x").get<bool>(), o.at("flip_y").get<bool>(),
      Bounded<int>(o.at("rotate_deg_clockwise"), 0, 270, "rotate_deg_clockwise", where)};
  if (h->orientation.rotate_deg % 90 != 0) {
    throw InputError(where, "bad manifest: rotate_deg_clockwise must be 0, 90, 180 or 270");
  }
  // The file size follows from the canonical size and the rotation; anything else would make
  // every pixel land somewhere else (or outside the image).
  const int file_w = Bounded<int>(g.at("file_size_px").at(0), 1, 16384, "file_size_px[0]", where);
  const int file_h = Bounded<int>(g.at("file_size_px").at(1), 1, 16384, "file_size_px[1]", where);
  if (file_w != h->FileWidth() || file_h != h->FileHeight()) {
    throw InputError(where, "bad manifest: file_size_px [" + std::to_string(file_w) + ", " +
                                std::to_string(file_h) + "] disagrees with canonical_size_px [" +
                                std::to_string(h->window.width) + ", " +
                                std::to_string(h->window.height) + "] rotated by " +
                                std::to_string(h->orientation.rotate_deg) + " degrees");
  }
}

void ReadPixels(const nlohmann::json& p, const std::string& where, ManifestHeader* h) {
  h->format = Named<FileFormat>(p.at("format"), "pixels.format", where);
  h->channels = Named<PixelFormat>(p.at("channels"), "pixels.channels", where);
  h->bit_depth = Bounded<int>(p.at("bit_depth"), 8, 16, "pixels.bit_depth", where);
  if (h->bit_depth != 8 && h->bit_depth != 16) {
    throw InputError(where, "bad manifest: pixels.bit_depth is " + std::to_string(h->bit_depth) +
                                "; expected 8 or 16");
  }
  h->compression = Named<Compression>(p.at("compression"), "pixels.compression", where);
  h->layout = Named<Layout>(p.at("layout"), "pixels.layout", where);
}

void ReadParts(const nlohmann::json& j, const std::string& where, ManifestHeader* h) {
  if (j.contains("depth")) {
    const auto& d = j.at("depth");
    ManifestHeader::Depth depth;
    depth.format = Named<FileFormat>(d.at("format"), "depth.format", where);
    if (!TraitsOf(depth.format).linear_half) {
      depth.scale_mm = Bounded<double>(d.at("scale_mm"), 1e-12, 1e12, "depth.scale_mm", where);
    }
    h->depth = depth;
  }
  if (j.contains("pyramid")) {
    const auto& py = j.at("pyramid");
    ManifestHeader::Pyramid pyramid;
    for (const auto& f : py.at("factors")) {
      const int factor = Bounded<int>(f, 2, 16384, "pyramid.factors[]", where);
      if (h->window.width % factor != 0 || h->window.height % factor != 0) {
        throw InputError(where, "bad manifest: pyramid factor " + std::to_string(factor) +
                                    " does not divide the canonical size");
      }
      pyramid.factors.push_back(factor);
    }
    pyramid.scene_depth_mm =
        Bounded<double>(py.at("scene_depth_mm"), 0, 1e9, "pyramid.scene_depth_mm", where);
    h->pyramid = pyramid;
  }
  h->lightfield = j.contains("lightfield");
}

}  // namespace

int ManifestHeader::FileWidth() const {
  return QuarterTurn(orientation) ? window.height : window.width;
}

int ManifestHeader::FileHeight() const {
  return QuarterTurn(orientation) ? window.width : window.height;
}

FileNaming ManifestHeader::Naming() const {
  FileNaming n;
  n.layout = layout;
  n.pattern = pattern;
  n.format = format;
  n.depth_format = depth ? depth->format : FileFormat::kExr;
  n.grid_nx = grid_nx;
  return n;
}

nlohmann::json HeaderToJson(const ManifestHeader& h) {
  nlohmann::json j;
  j["job_hash"] = h.provenance.job_hash;
  j["hogel_version"] = h.provenance.hogel_version;
  j["warnings"] = h.warnings;
  j["printer"] = h.printer;
  j["method"] = NameOf(h.method);
  j["geometry"] = GeometryJson(h);
  if (h.lightfield) {
    j["lightfield"] = {{"directions", kDirectionTableName},
                       {"samples", std::string(kLightFieldDir) + "/{row:04}/{col:04}.hls"},
                       {"format", "hogel light field, version 1 (formats/lightfield.h)"}};
  }
  if (h.depth) j["depth"] = DepthJson(*h.depth);
  if (h.pyramid) {
    j["pyramid"] = {{"factors", h.pyramid->factors},
                    {"files", std::string(kPyramidDir) + "/{factor}/{row:04}/{col:04}.tif"},
                    {"meaning",
                     "the canonical image (unoriented) reduced by the factor per axis, "
                     "each pixel the mean of a factor x factor block in linear light; "
                     "8-bit sRGB RGB, LZW TIFF; derived data for previews"},
                    {"scene_depth_mm", h.pyramid->scene_depth_mm}};
  }
  j["pixels"] = {{"format", NameOf(h.format)},
                 {"channels", NameOf(h.channels)},
                 {"bit_depth", h.bit_depth},
                 {"encoding", h.Linear() ? "linear, half float" : "sRGB"},
                 {"compression", NameOf(h.compression)},
                 {"layout", NameOf(h.layout)}};
  if (!h.pattern.empty()) j["file_pattern"] = h.pattern;
  return j;
}

ManifestHeader HeaderFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "bad manifest: the header is not a JSON object");
  ManifestHeader h;
  try {
    h.provenance.job_hash = j.at("job_hash").get<std::string>();
    h.provenance.hogel_version = j.value("hogel_version", std::string());
    h.warnings = j.value("warnings", std::vector<std::string>());
    h.printer = j.value("printer", std::string());
    h.method = Named<MethodKind>(j.at("method"), "method", where);
    ReadGeometry(j.at("geometry"), where, &h);
    ReadPixels(j.at("pixels"), where, &h);
    ReadParts(j, where, &h);
    if (j.contains("file_pattern")) {
      h.pattern = j.at("file_pattern").get<std::string>();
      if (!IsPlainRelativePath(h.pattern)) {
        throw InputError(where, "bad manifest: file_pattern \"" + h.pattern.substr(0, 80) +
                                    "\" is not a plain relative path");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where, std::string("bad manifest: ") + e.what());
  }
  return h;
}

}  // namespace hogel
