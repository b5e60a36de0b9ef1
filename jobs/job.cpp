#include "jobs/job.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include "common/file_io.h"
#include "common/hash.h"
#include "common/text.h"
#include "formats/image_files.h"
#include "formats/output_layout.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/resample.h"
#include "printers/file_pattern.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kMaxWindowPx = 16384;
constexpr double kHuge = 1e7;  // mm: anything beyond 10 km is a unit mistake

std::string Absolute(const std::string& p, const std::string& base_dir) {
  fs::path path(p);
  if (path.is_relative()) path = fs::path(base_dir) / path;
  std::error_code ec;
  fs::path absolute = fs::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal().string();
}

glm::dvec3 Vec3(ConfigTable& t, std::string_view key, glm::dvec3 fallback, double min, double max) {
  auto v = t.Numbers(key, {fallback.x, fallback.y, fallback.z}, 3, min, max);
  return {v[0], v[1], v[2]};
}

ObjectSpec ReadObject(ConfigTable& t) {
  ObjectSpec o;
  o.type = t.Enum("type", o.type);
  if (!t.Has("type")) t.Error("type", "is missing; expected \"sphere\", \"box\" or \"rect\"");
  o.center_mm = Vec3(t, "center_mm", o.center_mm, -kHuge, kHuge);
  if (o.type == ObjectType::kSphere) {
    o.radius_mm = t.Number("radius_mm", o.radius_mm, 1e-6, kHuge);
  } else if (o.type == ObjectType::kBox) {
    o.size_mm = Vec3(t, "size_mm", o.size_mm, 1e-6, kHuge);
  } else {
    auto s = t.Numbers("size_mm", {o.size_mm.x, o.size_mm.y}, 2, 1e-6, kHuge);
    o.size_mm = {s[0], s[1], 0.0};
  }
  o.color = Vec3(t, "color", o.color, 0.0, 1e3);
  o.specular = t.Number("specular", o.specular, 0.0, 1e3);
  o.shininess = t.Number("shininess", o.shininess, 1.0, 1e5);
  o.checker = int(t.Integer("checker", o.checker, 0, 1024));
  return o;
}

void ReadScene(ConfigTable& t, const std::string& base_dir, SceneSpec* s) {
  if (t.Has("mesh")) s->mesh = Absolute(t.String("mesh", ""), base_dir);
  if (t.Has("builtin")) s->builtin = t.Enum("builtin", BuiltinScene::kDemo);
  for (ConfigTable& o : t.Tables("objects")) s->objects.push_back(ReadObject(o));
  int sources = !s->mesh.empty() + s->builtin.has_value() + !s->objects.empty();
  if (sources == 0) {
    t.Error("mesh",
            "is missing; give one scene source: mesh = \"file\", builtin = \"demo\" or "
            "[[scene.objects]]");
  } else if (sources > 1) {
    const char* key = t.Has("builtin") ? "builtin" : "mesh";
    t.Error(key, "is one of " + std::to_string(sources) +
                     " scene sources; give exactly one scene source: mesh, builtin or "
                     "[[scene.objects]]");
  }
  std::error_code ec;
  if (!s->mesh.empty() && !fs::is_regular_file(s->mesh, ec)) {
    t.Error("mesh", "names \"" + ShortValue(s->mesh) + "\", which does not exist");
  }
  if (auto fit = t.Table("fit")) {
    s->placement = Placement::kFit;
    s->fit_center_mm = Vec3(*fit, "center_mm", s->fit_center_mm, -kHuge, kHuge);
    s->fit_radius_mm = fit->Number("radius_mm", s->fit_radius_mm, 1e-6, kHuge);
    if (!fit->Has("radius_mm")) fit->Error("radius_mm", "is missing; expected a radius in mm");
  }
  if (t.Has("transform")) {
    if (s->placement == Placement::kFit)
      t.Error("transform", "cannot be combined with [scene.fit]");
    s->placement = Placement::kTransform;
    auto m = t.Numbers("transform", {}, 16, -kHuge, kHuge);
    if (m.size() == 16) std::copy(m.begin(), m.end(), s->transform.begin());
  }
  s->placement = t.Enum("placement", s->placement);
  s->specular = t.Number("specular", s->specular, 0.0, 1e3);
  s->shininess = t.Number("shininess", s->shininess, 1.0, 1e5);
  s->background = Vec3(t, "background", s->background, 0.0, 1e3);
  s->ambient = t.Number("ambient", s->ambient, 0.0, 1e3);
  s->strict_textures = t.Bool("strict_textures", s->strict_textures);
  if (t.IsTable("simplify")) {
    auto simplify = t.Table("simplify");
    s->simplify_target_error_mm = simplify->Number("target_error_mm", 0.0, 1e-9, kHuge);
    if (!simplify->Has("target_error_mm")) {
      simplify->Error("target_error_mm", "is missing; expected the error bound in mm");
    }
  } else {
    s->simplify = t.Enum("simplify", s->simplify);
  }
  s->simplify_stated = t.Has("simplify");
  s->simplify_detail = t.Number("simplify_detail", s->simplify_detail, 1e-3, 1e3);
}

std::vector<LightSpec> DefaultLights() {
  LightSpec key{glm::normalize(glm::dvec3(-0.5, 0.7, 1.0)), glm::dvec3(1.0, 0.97, 0.92), 0.85};
  LightSpec fill{glm::normalize(glm::dvec3(0.6, -0.2, 0.8)), glm::dvec3(0.8, 0.85, 1.0), 0.3};
  return {key, fill};
}

// The defaults that depend on the printer: the 2PP window and DPP's match_2pp are a quarter of
// the printer's resolution per axis (what `report compare` calls W/4).
void MethodDefaultsFor(const PrinterProfile& printer, MethodOptions* m) {
  m->window_x = m->match_2pp_x = std::max(1, printer.slm_width_px / 4);
  m->window_y = m->match_2pp_y = std::max(1, printer.slm_height_px / 4);
}

// The output defaults that depend on the printer: its format, bit depth and compression; a
// per-row printer's depth files are TIFF pages like its colour files.
void OutputDefaultsFor(const PrinterProfile& printer, OutputOptions* o) {
  o->format = printer.file_format;
  o->bit_depth = printer.bit_depth;
  o->compression = printer.compression;
  if (printer.layout == Layout::kPerRow) o->depth_format = FileFormat::kTiff;
}

// name = "auto": the target, and nothing the planner chooses.
void ReadPlanner(ConfigTable& t, MethodOptions* m) {
  m->planner.enabled = true;
  m->planner.within_floor_db =
      t.Number("within_floor_db", m->planner.within_floor_db, 0.0, 20.0);
  // Every other key of [method] is a method's own: the planner chooses them.
  t.RefuseUnread(
      "cannot be combined with name = \"auto\", which chooses the configuration (give a "
      "method name to set it yourself)");
}

void ReadMethod(ConfigTable& t, const PrinterProfile& printer, MethodOptions* m) {
  MethodDefaultsFor(printer, m);
  // A method's name, or "auto" (the planner's), read once here.
  std::vector<std::string> names = AllNames<MethodKind>();
  names.push_back("auto");
  const std::string name = t.String("name", std::string(Name(m->name)), names);
  if (name == "auto") return ReadPlanner(t, m);
  m->name = FromName<MethodKind>(name).value_or(m->name);
  m->supersample = int(t.Integer("supersample", m->supersample, 1, 16));
  // "auto" in place of the window (2pp) or the level (dpp), with its detail and minimum window.
  auto read_auto = [&](std::string_view key) {
    if (!t.IsString(key)) return false;
    t.String(key, "auto", {"auto"});
    m->auto_resolution = true;
    m->detail = t.NumberOpen("detail", m->detail, 0, 64);
    if (t.Has("min_window")) {
      auto w = t.Integers("min_window", {1, 1}, 2, 1, kMaxWindowPx);
      m->min_window_x = int(w[0]);
      m->min_window_y = int(w[1]);
    }
    return true;
  };
  auto refuse_auto_keys = [&](std::string_view key) {
    for (std::string_view k : {"detail", "min_window"}) {
      if (t.Has(k)) t.Error(k, "needs " + std::string(key) + " = \"auto\"");
    }
  };
  if (m->name == MethodKind::kTwoPlane) {
    if (!read_auto("window")) {
      refuse_auto_keys("window");
      auto w = t.Integers("window", {m->window_x, m->window_y}, 2, 1, kMaxWindowPx);
      m->window_x = int(w[0]);
      m->window_y = int(w[1]);
    }
    m->filter = t.Enum("filter", m->filter);
  }
  if (m->name == MethodKind::kDpp) {
    // The resolution: level (the seed's, frequency 2^L), frequency, "auto", match_2pp, or
    // adaptive's max_level.
    if (auto adaptive = t.Table("adaptive")) {
      for (std::string_view k : {"level", "frequency", "match_2pp", "detail", "min_window"}) {
        if (t.Has(k))
          t.Error(k, "cannot be combined with adaptive, whose max_level sets the frequency");
      }
      AdaptiveOptions& a = m->adaptive;
      if (!adaptive->Has("max_level"))
        adaptive->Error("max_level", "is missing; expected the finest level, 1.." +
                                         std::to_string(DirectionSet::kMaxLevel));
      if (!adaptive->Has("tolerance"))
        adaptive->Error("tolerance",
                        "is missing; expected the largest difference left unrefined (linear RGB; "
                        "depth relative to the scene's size), >= 0");
      a.max_level = int(adaptive->Integer("max_level", 1, 1, DirectionSet::kMaxLevel));
      a.tolerance = adaptive->Number("tolerance", 0.0, 0.0, 1e3);
      a.min_level = int(adaptive->Integer("min_level", a.CoarseLevel(), 0, a.max_level));
      m->frequency = 1 << a.max_level;
    } else if (read_auto("level")) {
      if (t.Has("match_2pp")) t.Error("match_2pp", "cannot be combined with level = \"auto\"");
      if (t.Has("frequency")) t.Error("frequency", "cannot be combined with level = \"auto\"");
    } else {
      refuse_auto_keys("level");
      if (t.Has("level") && t.Has("frequency")) {
        t.Error("frequency", "cannot be combined with level; give one of them");
      }
      if (t.Has("level")) {
        m->frequency = 1 << int(t.Integer("level", 0, 0, DirectionSet::kMaxLevel));
      }
      if (t.Has("frequency")) {
        m->frequency = int(t.Integer("frequency", 1, 1, DirectionSet::kMaxFrequency));
      }
    }
    auto match = t.Integers("match_2pp", {m->match_2pp_x, m->match_2pp_y}, 2, 1, kMaxWindowPx);
    m->match_2pp_x = int(match[0]);
    m->match_2pp_y = int(match[1]);
    if (!m->auto_resolution && !m->adaptive.Enabled() && t.Has("match_2pp")) {
      for (std::string_view k : {"level", "frequency"}) {
        if (t.Has(k))
          t.Error("match_2pp", "cannot be combined with " + std::string(k) + "; give one of them");
      }
    }
    m->selection = t.Enum("selection", m->selection);
    m->cone_half_angle_deg = t.NumberOpen("cone_half_angle_deg", m->cone_half_angle_deg, 0, 180);
    if (t.Has("cone_half_angle_deg") && m->selection != DppSelection::kCone) {
      t.Error("cone_half_angle_deg", "needs selection = \"cone\"");
    }
    m->kernel = t.Enum("kernel", m->kernel);
    m->keep_lightfield = t.Bool("keep_lightfield", m->keep_lightfield);
  }
  m->planes = t.Enum("planes", m->planes);
  if (m->planes == Planes::kOrthogonal) {
    m->ortho_spacing = t.NumberOpen("ortho_spacing", m->ortho_spacing, 0, 16.0001);
    m->ortho_reconstruction = t.Enum("ortho_reconstruction", m->ortho_reconstruction);
    m->memory_budget_mb = t.Integer("memory_budget_mb", m->memory_budget_mb, 1, 16 << 20);
    if (m->supersample != 1) {
      t.Error("supersample", "must be 1 with planes = \"orthogonal\" (not supported yet)");
    }
  }
}

void ReadPrinterOf(ConfigTable& root, std::optional<ConfigTable>& hologram, const std::string& base,
                   Job* job, Diagnostics* diags) {
  if (auto inline_printer = root.Table("printer")) {
    job->printer = ReadPrinter(*inline_printer);
    return;
  }
  std::string name = hologram ? hologram->String("printer", "") : "";
  if (name.empty()) {
    root.Error(
        "hologram.printer", "is missing; name a profile (" + [] {
          std::string s;
          for (auto& n : ShippedPrinters()) s += (s.empty() ? "" : ", ") + n;
          return s;
        }() + ") or a profile file");
    return;
  }
  std::string path = FindPrinterFile(name, base);
  if (path.empty()) {
    hologram->Error("printer", "names \"" + ShortValue(name) +
                                   "\", which is neither a profile file nor a "
                                   "shipped profile");
    return;
  }
  try {
    job->printer = LoadPrinter(path);
  } catch (const InputError& e) {
    for (const Diagnostic& d : e.Items()) diags->Add(d.file, d.line, d.column, d.message);
  }
}

}  // namespace

void Job::CheckAgainstPrinter(std::vector<std::pair<std::string, std::string>>* issues) const {
  const PrinterProfile& p = printer;
  if (hogels_x > p.max_hogels_x || hogels_y > p.max_hogels_y) {
    issues->emplace_back("hologram.hogels", "is [" + std::to_string(hogels_x) + ", " +
                                                std::to_string(hogels_y) + "]; printer '" + p.name +
                                                "' prints at most [" +
                                                std::to_string(p.max_hogels_x) + ", " +
                                                std::to_string(p.max_hogels_y) + "]");
  }
  // A window given in printer pixels may not exceed the printer's.
  auto within_printer = [&](const char* key, int x, int y, const char* what) {
    if (x <= p.slm_width_px && y <= p.slm_height_px) return;
    issues->emplace_back(key, "is [" + std::to_string(x) + ", " + std::to_string(y) + "]; " + what +
                                  " may not exceed the printer's [" +
                                  std::to_string(p.slm_width_px) + ", " +
                                  std::to_string(p.slm_height_px) + "]");
  };
  if (method.name == MethodKind::kTwoPlane) {
    within_printer("method.window", method.window_x, method.window_y, "the 2PP window");
  }
  if (method.auto_resolution) {
    within_printer("method.min_window", method.min_window_x, method.min_window_y, "it");
  }
  if (method.name == MethodKind::kDpp && method.frequency < 0 && !method.auto_resolution) {
    Window printer_window = PrinterWindow(p);
    if (ResolveDppFrequency(method, printer_window) < 0) {
      issues->emplace_back("method.match_2pp",
                           "asks for samples finer than frequency " +
                               std::to_string(DirectionSet::kMaxFrequency) +
                               " can give; use a smaller 2PP window or an explicit frequency");
    }
  }
  if (p.layout == Layout::kPerRow && !TraitsOf(output.format).multipage) {
    issues->emplace_back("output.format", "must be \"tiff\": printer '" + p.name +
                                              "' writes one multi-page TIFF per hogel row");
  }
  if (p.layout == Layout::kPerRow && output.depth && !TraitsOf(output.depth_format).multipage) {
    issues->emplace_back(
        "output.depth_format",
        "must be \"tiff\": printer '" + p.name +
            "' writes one multi-page TIFF per hogel row, and its depth files follow");
  }
  // The file pattern over this job's grid and output folder: the profile alone knows neither.
  size_t max_name = 255;
  const size_t max_path = 4096;
  fs::path existing(output.dir);
  std::error_code ec;
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  if (long n = pathconf(existing.c_str(), _PC_NAME_MAX); n > 0) max_name = size_t(n);
  const size_t dir_chars = output.dir.size() + 1;
  const std::string problem = CheckPatternOnGrid(
      p.file_pattern, FormatExtension(output.format), hogels_x, hogels_y,
      p.layout == Layout::kPerRow, max_name, max_path > dir_chars ? max_path - dir_chars : 0);
  if (!problem.empty()) {
    issues->emplace_back("hologram.hogels", "with printer '" + ShortValue(p.name) +
                                                "', whose file pattern \"" +
                                                ShortValue(p.file_pattern) + "\" " + problem);
  }
  // Names hogel keeps for itself in the folder (fields expand to digits: one expansion shows
  // which names the pattern's files can have).
  const std::string reserved =
      ReservedPathProblem(ExpandPattern(p.file_pattern, 0, 0, 0, FormatExtension(output.format)));
  if (problem.empty() && !reserved.empty()) {
    issues->emplace_back("hologram.printer", "is '" + ShortValue(p.name) +
                                                 "', whose file pattern \"" +
                                                 ShortValue(p.file_pattern) + "\" " + reserved +
                                                 "; name the printer's files otherwise");
  }
}

std::vector<std::pair<std::string, std::string>> Job::Check(bool printer_known) const {
  std::vector<std::pair<std::string, std::string>> issues;
  if (printer_known) CheckAgainstPrinter(&issues);
  const auto& valid = CompressionsFor(output.format);
  if (std::find(valid.begin(), valid.end(), output.compression) == valid.end()) {
    issues.emplace_back("output.compression", "is \"" + std::string(Name(output.compression)) +
                                                  "\", which " + std::string(Name(output.format)) +
                                                  " files do not support");
  }
  if (TraitsOf(output.format).linear_half && output.bit_depth != 16) {
    issues.emplace_back("output.bit_depth", "must be 16 for exr (half float)");
  }
  if (method.name == MethodKind::kDpp && method.frequency > DirectionSet::kMaxFrequency) {
    issues.emplace_back("method.frequency", "is " + std::to_string(method.frequency) +
                                                "; expected 1.." +
                                                std::to_string(DirectionSet::kMaxFrequency) +
                                                " (level 0.." + std::to_string(kMaxDppLevel) + ")");
  }
  if (method.name == MethodKind::kDpp && method.kernel == DppKernel::kDepth &&
      method.keep_lightfield) {
    issues.emplace_back(
        "method.keep_lightfield",
        "cannot be combined with kernel = \"depth\": its printed images also hold lines "
        "traced at depth edges, which the kept samples do not");
  }
  // Orthogonal planes trace direction by direction, without depth and without the hogel's own
  // lines that the depth filter and kernel trace at edges.
  if (method.planes == Planes::kOrthogonal) {
    if (output.depth) {
      issues.emplace_back("output.depth",
                          "is not available with planes = \"orthogonal\"; use "
                          "planes = \"per_hogel\" to record depth");
    }
    if (method.name == MethodKind::kTwoPlane && method.filter == Filter::kDepth) {
      issues.emplace_back("method.filter", "\"depth\" needs planes = \"per_hogel\"");
    }
    if (method.name == MethodKind::kDpp && method.kernel == DppKernel::kDepth) {
      issues.emplace_back("method.kernel", "\"depth\" needs planes = \"per_hogel\"");
    }
    if (method.adaptive.Enabled()) {
      issues.emplace_back("method.adaptive",
                          "needs planes = \"per_hogel\": it refines each hogel's own "
                          "samples");
    }
  }
  if (scene.placement == Placement::kTransform) {
    glm::dmat4 m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m[c][r] = scene.transform[r * 4 + c];
    double det = glm::determinant(glm::dmat3(m));
    if (!(std::abs(det) > 1e-12) || m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1) {
      issues.emplace_back("scene.transform",
                          "must be an invertible affine matrix (row-major, last row 0 0 0 1)");
    }
  }
  if (scene.placement == Placement::kFit && !(scene.fit_radius_mm > 0)) {
    issues.emplace_back("scene.fit.radius_mm", "must be > 0");
  }
  return issues;
}

Job ParseJob(const std::string& text, const std::string& file, const std::string& base_dir) {
  Diagnostics diags;
  Job job;
  job.file.path = file;
  std::optional<ConfigTable> root = ConfigTable::ParseText(text, file, &diags);
  if (!root) diags.ThrowIfAny();
  if (auto scene = root->Table("scene")) {
    ReadScene(*scene, base_dir, &job.scene);
  } else {
    root->Error("scene", "is missing; expected a [scene] table with mesh, builtin or objects");
  }
  std::vector<ConfigTable> lights = root->Tables("lights");
  for (ConfigTable& l : lights) {
    LightSpec light;
    glm::dvec3 d = Vec3(l, "direction", light.direction, -1e6, 1e6);
    if (!(glm::length(d) > 0)) l.Error("direction", "must not be the zero vector");
    if (glm::length(d) > 0)
      light.direction = d;  // normalised in BuildScene: keeps round trips exact
    light.color = Vec3(l, "color", light.color, 0.0, 1e3);
    light.intensity = l.Number("intensity", light.intensity, 0.0, 1e6);
    job.lights.push_back(light);
  }
  if (!root->Has("lights")) job.lights = DefaultLights();
  std::optional<ConfigTable> hologram = root->Table("hologram");
  if (!hologram) root->Error("hologram", "is missing; expected [hologram] with hogels and printer");
  const size_t before_printer = diags.Items().size();
  ReadPrinterOf(*root, hologram, base_dir, &job, &diags);
  const bool printer_ok = diags.Items().size() == before_printer && !job.printer.name.empty();
  if (hologram) {
    auto hogels = hologram->Integers("hogels", {1, 1}, 2, 1, 100000);
    if (!hologram->Has("hogels")) hologram->Error("hogels", "is missing; expected [columns, rows]");
    job.hogels_x = int(hogels[0]);
    job.hogels_y = int(hogels[1]);
  }
  if (auto method = root->Table("method")) {
    ReadMethod(*method, job.printer, &job.method);
  } else {
    ConfigTable empty = *ConfigTable::ParseText("", file, &diags);
    ReadMethod(empty, job.printer, &job.method);
  }
  if (!job.method.planner.enabled) job.scene.simplify_stated = false;
  OutputDefaultsFor(job.printer, &job.output);
  job.output.dir = Absolute("out", base_dir);
  if (auto out = root->Table("output")) {
    if (out->Has("dir")) job.output.dir = Absolute(out->String("dir", "out"), base_dir);
    job.output.format = out->Enum("format", job.output.format);
    if (out->Has("format") && !out->Has("compression")) {
      job.output.compression = CompressionsFor(job.output.format).back();
    }
    job.output.bit_depth = int(out->Integer("bit_depth", job.output.bit_depth, 8, 16));
    if (job.output.bit_depth != 8 && job.output.bit_depth != 16) {
      out->Error("bit_depth", "must be 8 or 16");
    }
    job.output.compression = out->Enum("compression", job.output.compression);
    job.output.depth = out->Bool("depth", job.output.depth);
    job.output.depth_format = out->Enum("depth_format", job.output.depth_format);
    if (out->Has("depth_format") && !job.output.depth)
      out->Error("depth_format", "needs depth = true");
    job.output.preview_pyramid = out->Bool("preview_pyramid", job.output.preview_pyramid);
  }
  root->ReportUnused();
  // Cross-field checks in the same pass as the per-key ones, so every problem is reported at once;
  // those that need the printer only when it was read.
  for (const auto& [key, message] : job.Check(printer_ok)) root->Error(key, message);
  diags.ThrowIfAny();
  return job;
}

Job JobFor(const PrinterProfile& printer, const std::string& out_dir) {
  Job job;
  job.file.path = "(a job built by hogel)";
  job.lights = DefaultLights();
  job.printer = printer;
  MethodDefaultsFor(printer, &job.method);
  OutputDefaultsFor(printer, &job.output);
  job.output.dir = Absolute(out_dir, fs::current_path().string());
  return job;
}

std::vector<std::string> JobProblems(const Job& job) {
  std::vector<std::string> problems;
  const auto printer = job.printer.Check();
  for (const auto& [key, message] : printer) problems.push_back("'printer." + key + "' " + message);
  for (const auto& [key, message] : job.Check(printer.empty())) {
    problems.push_back("'" + key + "' " + message);
  }
  return problems;
}

Job LoadJob(const std::string& path) {
  const std::string text = ReadInputFile(path, kMaxConfigBytes, "job file");
  std::error_code ec;
  std::string base = fs::absolute(fs::path(path), ec).parent_path().string();
  return ParseJob(text, path, base);
}

}  // namespace hogel
