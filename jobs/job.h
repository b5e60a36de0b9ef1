// Job files: what to render (scene, placement, lights), on which printer, with which method, and
// where the output goes. Read from TOML with every problem reported at once (file:line:column);
// written back resolved (absolute paths, the printer profile inline), and re-reading the resolved
// job gives an equal Job.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "pipeline/method_options.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "printers/profile.h"

namespace hogel {

// Placement of the scene in the hologram frame (mm): kFit scales and moves the scene's bounding
// box so its centre is fit_center_mm and its half diagonal fit_radius_mm; kTransform applies
// `transform` (row-major 4x4, scene units -> mm); kNone keeps the scene's own coordinates.
enum class Placement { kNone, kFit, kTransform };
template <>
struct EnumNames<Placement> {
  static constexpr std::array<std::pair<Placement, std::string_view>, 3> kNames{
      {{Placement::kNone, "none"}, {Placement::kFit, "fit"}, {Placement::kTransform, "transform"}}};
};

// Mesh detail (scene/mesh_simplify.h): kAuto simplifies each mesh to the error bound the
// printer cannot resolve at the mesh's depth (SimplifyBoundMm); `simplify = { target_error_mm
// = X }` gives the bound instead (SceneSpec::simplify_target_error_mm).
enum class SimplifyMode { kNone, kAuto };
template <>
struct EnumNames<SimplifyMode> {
  static constexpr std::array<std::pair<SimplifyMode, std::string_view>, 2> kNames{
      {{SimplifyMode::kNone, "none"}, {SimplifyMode::kAuto, "auto"}}};
};

struct SceneSpec {
  // Exactly one source: a mesh file, a built-in scene, or a list of objects.
  std::string mesh;  // absolute path of an Assimp-readable file
  std::optional<BuiltinScene> builtin;
  std::vector<ObjectSpec> objects;  // procedural objects, already in hologram mm
  Placement placement = Placement::kNone;
  glm::dvec3 fit_center_mm{0.0};
  double fit_radius_mm = 10.0;
  std::array<double, 16> transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  double specular = 0.25;      // highlight weight given to mesh materials
  double shininess = 32.0;     // Blinn-Phong exponent for mesh materials
  glm::dvec3 background{0.0};  // linear RGB of lines that meet nothing
  double ambient = 0.15;
  // A texture that is missing or cannot be decoded: false renders the material's base colour with
  // a warning (in the log, stats and manifest); true refuses the job.
  bool strict_textures = false;
  SimplifyMode simplify = SimplifyMode::kNone;
  std::optional<double> simplify_target_error_mm;  // the table form; then `simplify` is unused
  double simplify_detail = 1.0;  // multiplies the automatic bound (larger: coarser meshes)
  // The job gives `simplify` (either form). Kept only for method.name = "auto", where leaving it
  // out lets the planner decide (PlannerDecidesSimplify); false for every other job.
  bool simplify_stated = false;
  bool SimplifyRequested() const {
    return simplify_target_error_mm.has_value() || simplify == SimplifyMode::kAuto;
  }
  // The same scene with its meshes as the file has them: what ground truth and the printer floor
  // are traced on (preview, reports), so that a simplification's own error is seen.
  SceneSpec Unsimplified() const {
    SceneSpec full = *this;
    full.simplify = SimplifyMode::kNone;
    full.simplify_target_error_mm.reset();
    full.simplify_detail = 1.0;
    return full;
  }
  bool operator==(const SceneSpec&) const = default;
};

struct LightSpec {
  glm::dvec3 direction{0, 0, 1};  // toward the light, hologram frame (any length > 0)
  glm::dvec3 color{1.0};
  double intensity = 1.0;
  bool operator==(const LightSpec&) const = default;
};

struct OutputOptions {
  std::string dir;                              // absolute path of the output folder
  FileFormat format = FileFormat::kTiff;        // default: the printer's
  int bit_depth = 8;                            // 8 or 16 (default: the printer's)
  Compression compression = Compression::kLzw;  // default: the printer's
  // A depth image per hogel (formats/hogel_writer.h, DepthOutput): exr (float) for per-hogel
  // printers, tiff (16-bit, multi-page) for per-row printers unless given.
  bool depth = false;
  FileFormat depth_format = FileFormat::kExr;
  // Reduced copies of every hogel image for fast previews (formats/pyramid.h).
  bool preview_pyramid = true;
  bool operator==(const OutputOptions&) const = default;
};

// Where a job was read from, for messages. Not part of what the job is: two jobs that render the
// same are equal wherever they were read from.
struct SourceFile {
  std::string path;
  bool operator==(const SourceFile&) const { return true; }
};

struct Job {
  SourceFile file;
  SceneSpec scene;
  std::vector<LightSpec> lights;  // default: a key light from the upper left and a fill light
  int hogels_x = 1, hogels_y = 1;
  PrinterProfile printer;
  MethodOptions method;
  OutputOptions output;

  // Cross-field problems as (key, message), e.g. a grid beyond the printer's maximum; those that
  // need the printer profile only when `printer_known` (it was read without problems).
  std::vector<std::pair<std::string, std::string>> Check(bool printer_known = true) const;
  bool operator==(const Job&) const = default;

 private:
  void CheckAgainstPrinter(std::vector<std::pair<std::string, std::string>>* issues) const;
};

// method.name = "auto" with `simplify` left out: the planner decides whether the meshes are
// simplified (jobs/method_planner.h), as it decides the method.
inline bool PlannerDecidesSimplify(const Job& job) {
  return job.method.planner.enabled && !job.scene.simplify_stated;
}

// A job built in code rather than read (reports): the defaults a job file gets on `printer` —
// lights, the output format, bit depth and compression of the printer, the method's
// printer-relative window — and the output in `out_dir` (absolute). Check it with JobProblems.
Job JobFor(const PrinterProfile& printer, const std::string& out_dir);
// Every problem of such a job, as a job file's reader reports them ("'key' message"): the
// printer's, and the job's own (Job::Check). Empty when it can run.
std::vector<std::string> JobProblems(const Job& job);

// Reads a job file; relative paths are relative to the job file's folder. Throws InputError with
// every problem (of the job and of the printer profile it names).
Job LoadJob(const std::string& path);
// Reads job text; `file` names it in messages, `base_dir` resolves relative paths.
Job ParseJob(const std::string& text, const std::string& file, const std::string& base_dir);
// The resolved job as TOML (absolute paths, printer inline, every default spelled out).
std::string JobToToml(const Job& job);
// Identifies a job's output: the canonical form of the resolved job (without the output folder),
// the mesh file's checksum and those of the external texture files the mesh uses
// (SceneDesc::texture_sources, from BuildScene; a texture that was not found counts as missing).
// Runs of jobs with the same hash produce the same files; reformatting the job file does not
// change it.
std::string JobHash(const Job& job, const std::vector<TextureSource>& textures);

}  // namespace hogel
