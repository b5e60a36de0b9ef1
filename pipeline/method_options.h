// What a job says about how to sample the light field — the method, its window or DPP level,
// filters and kernels, adaptive DPP, orthogonal planes — and the closed sets it names, apart from
// the methods themselves (pipeline/method.h): a job (jobs/job.h) needs the options, not the
// tracers. Also the rules every reader of the options shares: the DPP frequency a job uses, the
// 2PP window's margin, and a method's footprint, which `plan` prices and each method reports.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string_view>
#include <utility>

#include "common/enum_names.h"
#include "common/run_kinds.h"
#include "printers/geometry.h"

namespace hogel {

// 2pp: how the traced window is resampled to the printer's (pipeline/resample.h).
enum class Filter { kNearest, kBilinear, kCatmullRom, kLanczos3, kDepth };
template <>
struct EnumNames<Filter> {
  static constexpr std::array<std::pair<Filter, std::string_view>, 5> kNames{
      {{Filter::kNearest, "nearest"},
       {Filter::kBilinear, "bilinear"},
       {Filter::kCatmullRom, "catmull-rom"},
       {Filter::kLanczos3, "lanczos3"},
       {Filter::kDepth, "depth"}}};
};

// constant: the sample whose pencil holds the pixel's direction; linear: spherical barycentric;
// depth: linear where the samples it blends see one continuous surface, the pixel's own line traced
// where their depths show an edge between them (pipeline/resample.h, OneSurface).
enum class DppKernel { kConstant, kLinear, kDepth };
// window: the samples the kernel needs for every printer pixel; cone: every sample within a cone.
enum class DppSelection { kWindow, kCone };
template <>
struct EnumNames<DppKernel> {
  static constexpr std::array<std::pair<DppKernel, std::string_view>, 3> kNames{
      {{DppKernel::kConstant, "constant"},
       {DppKernel::kLinear, "linear"},
       {DppKernel::kDepth, "depth"}}};
};
template <>
struct EnumNames<DppSelection> {
  static constexpr std::array<std::pair<DppSelection, std::string_view>, 2> kNames{
      {{DppSelection::kWindow, "window"}, {DppSelection::kCone, "cone"}}};
};

// method.adaptive: the finest level (frequency 2^max_level), the coarse level traced in full and
// the tolerance. Disabled when max_level < 0.
struct AdaptiveOptions {
  static constexpr int kDefaultSteps = 2;  // coarse level default: max_level - 2 (16x fewer)
  int max_level = -1;
  int min_level = -1;  // -1: max(0, max_level - kDefaultSteps)
  double tolerance = 0;
  bool Enabled() const { return max_level >= 0; }
  int CoarseLevel() const {
    return min_level >= 0 ? min_level : std::max(0, max_level - kDefaultSteps);
  }
  bool operator==(const AdaptiveOptions&) const = default;
};

// window = "auto" (pipeline/auto_resolution.h).
// Calibrated with `hogel report compare --details` on the duck, the demo and the deep scene
// (README, "Resolution from depth"): the smallest detail that keeps window = "auto" within 0.5 dB
// of the printer floor on all three (the duck, with fine texture close to the plate, decides it).
inline constexpr double kDefaultDetail = 5.0;

// method.name = "auto" (jobs/method_planner.h): the run chooses the configuration itself, the one
// of least predicted cost whose views are within `within_floor_db` of the printer floor on a
// measured sample of hogels. Until it has chosen, the other options hold the job's defaults.
inline constexpr double kDefaultWithinFloorDb = 0.1;
struct PlannerOptions {
  bool enabled = false;
  double within_floor_db = kDefaultWithinFloorDb;
  bool operator==(const PlannerOptions&) const = default;
};

// Orthogonal planes: how a hogel's radiance is read from the orthographic images (pipeline/ortho.h).
enum class OrthoReconstruction { kBilinear, kNearest };
template <>
struct EnumNames<OrthoReconstruction> {
  static constexpr std::array<std::pair<OrthoReconstruction, std::string_view>, 2> kNames{
      {{OrthoReconstruction::kBilinear, "bilinear"}, {OrthoReconstruction::kNearest, "nearest"}}};
};

struct MethodOptions {
  MethodKind name = MethodKind::kTwoPlane;
  int supersample = 1;  // directions per pixel axis (dpp: n x n per pencil)
  int window_x = 320;   // 2pp: traced window size, columns
  int window_y = 256;   // 2pp: rows
  // 2pp window = "auto" / dpp level = "auto": window_x/y (2pp) or match_2pp (dpp) are chosen from
  // the scene's depth before rendering (pipeline/auto_resolution.h); until then they hold the
  // printer-relative defaults.
  bool auto_resolution = false;
  double detail = kDefaultDetail;          // auto: twice the value samples twice as finely
  int min_window_x = 0, min_window_y = 0;  // auto: never coarser than this (0 = no bound)
  Filter filter = Filter::kLanczos3;       // 2pp: resampling filter (depth: pipeline/resample.h)
  int frequency = -1;     // dpp: geodesic frequency 1..512 (level L = 2^L), or -1 to
                          //      use match_2pp
  int match_2pp_x = 320;  // dpp: the 2PP window whose largest pixel solid angle the
  int match_2pp_y = 256;  //      set's largest sample must not exceed (seed's rule)
  DppSelection selection = DppSelection::kWindow;
  double cone_half_angle_deg = 0;  // dpp cone: half-angle around +z, 0 = as narrow as possible
  DppKernel kernel = DppKernel::kLinear;
  bool keep_lightfield = false;  // dpp: also write the samples (formats/lightfield.h)
  AdaptiveOptions adaptive;      // dpp: refine per hogel (pipeline/adaptive_dpp.h); sets the
                                 //      frequency to 2^max_level
  Planes planes = Planes::kPerHogel;
  double ortho_spacing = 1.0;  // orthogonal: sample spacing in hogel pitches
  OrthoReconstruction ortho_reconstruction = OrthoReconstruction::kBilinear;  // orthogonal
  int64_t memory_budget_mb = 1024;  // orthogonal: bound on the light-field tile buffer
  PlannerOptions planner;           // name = "auto"
  bool operator==(const MethodOptions&) const = default;
};

// The method as a job names it: "auto" while the planner has not chosen, else the method's name.
inline std::string_view MethodNameOf(const MethodOptions& m) {
  return m.planner.enabled ? std::string_view("auto") : Name(m.name);
}

// The DPP frequency a job uses: adaptive's finest level, the explicit one, or the seed's rule
// against match_2pp over the printer's window (MatchFrequency). -1 when no frequency up to 512 is
// fine enough.
int ResolveDppFrequency(const MethodOptions& options, const Window& printer);

// The samples 2pp traces beyond its window on every side: 1 for the depth filter (without it, a
// silhouette between the outermost sample centres and the window's border, half a sample wide,
// would be seen by no tap), else 0. A traced 2pp window is (M + 2m) x (N + 2m).
int TwoPlaneMargin(const MethodOptions& options);

// What a method costs per hogel, from its options alone: the traced window (direct and 2pp: the
// window with its margin; dpp: D x 1), the lines traced per hogel before culling (samples x
// supersample^2), the tables it precomputes and the scratch one worker thread holds. For dpp,
// `dpp_directions` is the selection's size D when a table gives it; -1 estimates it from the
// window's solid angle (1.3 x the window over the mean sample).
struct Footprint {
  int traced_w = 0, traced_h = 0;
  int64_t samples_per_hogel = 0;
  int64_t table_bytes = 0;   // dpp: the direction set, the gather table, the selected directions
  int64_t thread_bytes = 0;  // the traced window and (2pp) the resampler's intermediate rows
  bool traces_edges = false;  // the depth filter or kernel: a printer-size depth image per thread
};
Footprint MethodFootprint(const MethodOptions& options, const Window& printer,
                          int64_t dpp_directions = -1);

}  // namespace hogel
