// The render loop: every requested hogel through the method and into the sink, in parallel over
// hogels with per-thread scratch. Each hogel is rendered and consumed by one task, so tracing,
// resampling and writing of different hogels overlap across threads, and memory stays bounded by
// (threads x one hogel) whatever the hologram size.
#pragma once

#include <atomic>
#include <vector>

#include "common/image.h"
#include "common/progress.h"
#include "pipeline/method.h"
#include "printers/geometry.h"

namespace hogel {

struct RenderTotals {
  int64_t hogels = 0;
  int64_t lines_traced = 0;
  int64_t lines_culled = 0;
  int64_t lines_hit = 0;  // of the traced, those that met a surface
  int64_t printer_pixels = 0;
  int64_t edge_pixels = 0;      // depth filter/kernel: printer pixels traced at edges
  double trace_seconds = 0;     // thread time, summed over workers
  double resample_seconds = 0;  // thread time
  double sink_seconds = 0;      // thread time in the sink (encode + write)
  double wall_seconds = 0;
  AdaptiveCounts adaptive;  // adaptive DPP
  // Adds another batch's (the rows an MPI rank renders one after another): wall times add too.
  RenderTotals& operator+=(const RenderTotals& o) {
    hogels += o.hogels;
    lines_traced += o.lines_traced;
    lines_culled += o.lines_culled;
    lines_hit += o.lines_hit;
    printer_pixels += o.printer_pixels;
    edge_pixels += o.edge_pixels;
    trace_seconds += o.trace_seconds;
    resample_seconds += o.resample_seconds;
    sink_seconds += o.sink_seconds;
    wall_seconds += o.wall_seconds;
    adaptive.Add(o.adaptive);
    return *this;
  }
};

// Renders `hogels` (any order; each is independent) and hands each image, and with `depth` its
// depth image, to `sink`. Stops early, without error, when progress->Cancelled(). Worker
// exceptions propagate to the caller.
RenderTotals RenderHogels(Method& method, const HogelGrid& grid,
                          const std::vector<HogelIndex>& hogels, HogelSink* sink,
                          Progress* progress, bool depth = false);

}  // namespace hogel
