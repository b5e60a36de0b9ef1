// A sampling method turns a hogel centre into that hogel's canonical printer image. One interface,
// the variants in methods.cpp, chosen by name (pbrt-v4's Camera::Create pattern).
//
//   direct  every printer pixel traced, optionally n x n supersampled: the reference.
//   2pp     an M x N front window traced, resampled to the printer's W x H with a named filter.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/image.h"
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"
#include "printers/geometry.h"

namespace hogel {

struct MethodOptions {
  std::string name = "2pp";          // "direct" or "2pp"
  int supersample = 1;               // directions per pixel axis (direct: printer pixels; 2pp: window)
  int window_x = 320;                // 2pp: traced window size, columns
  int window_y = 256;                // 2pp: rows
  std::string filter = "lanczos3";   // 2pp: resampling filter, see FilterNames()
  bool operator==(const MethodOptions&) const = default;
};

const std::vector<std::string>& MethodNames();

// Per-hogel work counters, summed by the render loop.
struct HogelCounters {
  TraceCounters trace;
  double trace_seconds = 0;     // thread time
  double resample_seconds = 0;  // thread time
};

class Method {
 public:
  virtual ~Method() = default;
  // Renders the printer image of the hogel centred at `p` into `out` (linear RGB, printer W x H).
  // Thread-safe when every concurrent caller passes its own `slot` (< MaxWorkerSlots()).
  virtual void RenderHogel(const glm::dvec3& p, ImageF* out, int slot,
                           HogelCounters* counters) = 0;
  // Lines per hogel before culling (samples x supersampling).
  virtual int64_t LinesPerHogel() const = 0;
  // Size of the traced window (what 2PP stores per hogel before resampling).
  virtual Window SampleWindow() const = 0;
  // Bytes of per-job precomputed tables (resampling weights).
  virtual size_t TableBytes() const { return 0; }

  // Throws std::invalid_argument naming the valid methods for an unknown name.
  static std::unique_ptr<Method> Create(const MethodOptions& options, const RayScene& scene,
                                        const Window& printer_window);
};

}  // namespace hogel
