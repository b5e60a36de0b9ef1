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
#include "pipeline/method_options.h"
#include "pipeline/adaptive_dpp.h"
#include "pipeline/auto_resolution.h"
#include "pipeline/cached_tables.h"
#include "pipeline/dpp_table.h"
#include "pipeline/ray_scene.h"
#include "pipeline/resample.h"
#include "pipeline/window_tracer.h"
#include "printers/geometry.h"

namespace hogel {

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
