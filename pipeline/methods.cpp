#include <stdexcept>

#include "common/parallel.h"
#include "common/stats.h"
#include "pipeline/method.h"
#include "pipeline/resample.h"

namespace hogel {
namespace {

// direct: the window tracer at the printer's resolution.
class DirectMethod : public Method {
 public:
  DirectMethod(const RayScene& scene, const Window& printer, int supersample)
      : tracer_(scene, printer, supersample) {}

  void RenderHogel(const glm::dvec3& p, ImageF* out, int, HogelCounters* c) override {
    Stopwatch watch;
    tracer_.Render(p, out, &c->trace);
    c->trace_seconds += watch.Seconds();
  }
  int64_t LinesPerHogel() const override { return tracer_.LinesPerHogel(); }
  Window SampleWindow() const override { return tracer_.GetWindow(); }

 private:
  WindowTracer tracer_;
};

// 2pp: trace the M x N front window, then resample it to the printer window.
class TwoPlaneMethod : public Method {
 public:
  TwoPlaneMethod(const RayScene& scene, const Window& printer, const MethodOptions& o)
      : tracer_(scene, Window{printer.tan_half_x, printer.tan_half_y, o.window_x, o.window_y},
                o.supersample),
        resampler_(o.window_x, o.window_y, printer.width, printer.height, o.filter),
        scratch_(MaxWorkerSlots()) {}

  void RenderHogel(const glm::dvec3& p, ImageF* out, int slot, HogelCounters* c) override {
    Scratch& s = scratch_[slot];
    Stopwatch trace;
    tracer_.Render(p, &s.window, &c->trace);
    c->trace_seconds += trace.Seconds();
    Stopwatch resample;
    resampler_.Apply(s.window, out, &s.rows);
    c->resample_seconds += resample.Seconds();
  }
  int64_t LinesPerHogel() const override { return tracer_.LinesPerHogel(); }
  Window SampleWindow() const override { return tracer_.GetWindow(); }
  size_t TableBytes() const override { return resampler_.TableBytes(); }

 private:
  struct Scratch {
    ImageF window;
    std::vector<float> rows;
  };
  WindowTracer tracer_;
  Resampler resampler_;
  std::vector<Scratch> scratch_;
};

}  // namespace

const std::vector<std::string>& MethodNames() {
  static const std::vector<std::string> v{"direct", "2pp"};
  return v;
}

std::unique_ptr<Method> Method::Create(const MethodOptions& o, const RayScene& scene,
                                       const Window& printer) {
  if (o.name == "direct") return std::make_unique<DirectMethod>(scene, printer, o.supersample);
  if (o.name == "2pp") return std::make_unique<TwoPlaneMethod>(scene, printer, o);
  throw std::invalid_argument("unknown method '" + o.name + "'; the methods are direct, 2pp");
}

}  // namespace hogel
