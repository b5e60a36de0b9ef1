// A sampling method turns a hogel centre into that hogel's canonical printer image. One interface,
// the variants in methods.cpp, chosen by name (pbrt-v4's Camera::Create pattern).
//
//   direct  every printer pixel traced, optionally n x n supersampled: the reference.
//   2pp     an M x N front window traced, resampled to the printer's W x H with a named filter.
//   dpp     the isotropic icosahedral samples the printer needs, traced in space-filling order and
//           gathered into the printer's window through a per-job table (pipeline/dpp_table.h).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/image.h"
#include "common/run_kinds.h"
#include "pipeline/adaptive_dpp.h"
#include "pipeline/auto_resolution.h"
#include "pipeline/cached_tables.h"
#include "pipeline/dpp_table.h"
#include "pipeline/ray_scene.h"
#include "pipeline/resample.h"
#include "pipeline/window_tracer.h"
#include "printers/geometry.h"

namespace hogel {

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
  bool operator==(const MethodOptions&) const = default;
};

// The DPP frequency a job uses: adaptive's finest level, the explicit one, or the seed's rule
// against match_2pp over the printer's window (MatchFrequency). -1 when no frequency up to 512 is
// fine enough.
int ResolveDppFrequency(const MethodOptions& options, const Window& printer);

// Receives the raw DPP samples of each hogel (keep_lightfield). Called from worker threads.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  // Called once, before any samples: the frequency, and per selected sample its triangle index,
  // direction and solid angle (sr), in the order of the samples.
  virtual void BeginDirections(int frequency, const std::vector<int64_t>& triangles,
                               const std::vector<glm::dvec3>& directions,
                               const std::vector<double>& solid_angles) = 0;
  // `rgb`: 3 linear floats per selected direction, in the table's order. Adaptive DPP also passes
  // the hogel's `leaves`, from which `rgb` follows (pipeline/adaptive_dpp.h); else null.
  virtual void ConsumeSamples(HogelIndex hogel, const std::vector<float>& rgb,
                              const SampleLeaves* leaves) = 0;
};

// The samples 2pp traces beyond its window on every side: 1 for the depth filter (without it, a
// silhouette between the outermost sample centres and the window's border, half a sample wide,
// would be seen by no tap), else 0. A traced 2pp window is (M + 2m) x (N + 2m).
int TwoPlaneMargin(const MethodOptions& options);

// The pixel-centre directions of a window, row-major (row 0 at the top).
std::vector<glm::dvec3> WindowDirections(const Window& window);

// Per-hogel work counters, summed by the render loop.
// What a method reports about itself for stats.json.
struct MethodReport {
  int64_t lines_per_hogel = 0;     // lines per hogel before culling (samples x supersampling)
  int traced_w = 0, traced_h = 0;  // traced window (direct, 2pp); dpp: D x 1
  size_t table_bytes = 0;          // precomputed resampling tables
  double table_seconds = 0;        // time to build them, or to read them from the cache
  TableSource table_source = TableSource::kNone;
  int dpp_frequency = -1;
  int64_t directions = 0;  // dpp: D, the selected samples
  int64_t directions_inside_window = 0, directions_margin = 0;
  double cone_half_angle_deg = 0;
};

struct HogelCounters {
  TraceCounters trace;
  double trace_seconds = 0;     // thread time
  double resample_seconds = 0;  // thread time
  int64_t edge_pixels = 0;      // depth filter/kernel: printer pixels traced at depth edges
  AdaptiveCounts adaptive;      // adaptive DPP
};

class Method {
 public:
  virtual ~Method() = default;
  // Renders the printer image of the hogel centred at `p` into `out` (linear RGB, printer W x H)
  // and, with `depth`, its depth image (printer W x H x 1, mm along each pixel's line: direct the
  // nearest of the pixel's sub-samples, 2pp and dpp the traced sample nearest to the pixel's
  // direction, or the pixel's own line where the depth filter traced it).
  // Thread-safe when every concurrent caller passes its own `slot` (< MaxWorkerSlots()).
  virtual void RenderHogel(HogelIndex hogel, const glm::dvec3& p, ImageF* out, int slot,
                           HogelCounters* counters, ImageF* depth = nullptr) = 0;
  // RenderHogel with the printer image handed to `rows` (common/image.h: Begin, then bands of
  // kBandRows rows, each while it is in cache) instead of kept whole: the same values. 2pp hands
  // over its resampler's rows and dpp its gather's as they are computed; the depth filter and
  // kernel (which trace pixels anywhere in the image after the resample) and direct (whose image
  // is its trace) render the whole image and hand it over as one band, which this default does.
  virtual void RenderRows(HogelIndex hogel, const glm::dvec3& p, RowSink* rows, int slot,
                          HogelCounters* counters, ImageF* depth = nullptr);
  virtual MethodReport Report() const = 0;

  // For direction-orthogonal planes (pipeline/ortho.h), which trace direction by direction: the
  // directions one hogel samples (supersampling aside), in the method's order...
  virtual std::vector<glm::dvec3> SampleDirections() const = 0;
  // ... and the rest of RenderHogel for samples traced elsewhere: `samples` holds 3 linear floats
  // per SampleDirections() entry; `out` gets the printer image. Thread-safe per slot. Not for the
  // depth filter and kernel, which need depth and the hogel's own lines: jobs refuse them with
  // orthogonal planes (jobs/job.cpp), and FinishHogel throws std::logic_error.
  virtual void FinishHogel(HogelIndex hogel, const std::vector<float>& samples, ImageF* out,
                           int slot, HogelCounters* counters) = 0;

  // Throws std::invalid_argument describing a configuration that cannot work. `keep` receives
  // DPP samples when keep_lightfield is set. With `cache`, the DPP table is read from it when it
  // holds this configuration's (checked, never trusted), else built and offered to it; the
  // method's output is the same either way.
  static std::unique_ptr<Method> Create(const MethodOptions& options, const RayScene& scene,
                                        const Window& printer_window, SampleSink* keep = nullptr,
                                        TableCache* cache = nullptr);
};

}  // namespace hogel
