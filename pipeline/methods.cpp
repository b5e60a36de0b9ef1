#include <stdexcept>

#include "common/parallel.h"
#include "common/stats.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/method.h"
#include "pipeline/resample.h"

namespace hogel {
namespace {

// direct: the window tracer at the printer's resolution.
class DirectMethod : public Method {
 public:
  DirectMethod(const RayScene& scene, const Window& printer, int supersample)
      : tracer_(scene, printer, supersample) {}

  void RenderHogel(HogelIndex, const glm::dvec3& p, ImageF* out, int, HogelCounters* c) override {
    Stopwatch watch;
    tracer_.Render(p, out, &c->trace);
    c->trace_seconds += watch.Seconds();
  }
  MethodReport Report() const override {
    MethodReport r;
    r.lines_per_hogel = tracer_.LinesPerHogel();
    r.traced_w = tracer_.GetWindow().width;
    r.traced_h = tracer_.GetWindow().height;
    return r;
  }
  std::vector<glm::dvec3> SampleDirections() const override {
    return WindowDirections(tracer_.GetWindow());
  }
  void FinishHogel(HogelIndex, const std::vector<float>& samples, ImageF* out, int,
                   HogelCounters*) override {
    const Window& w = tracer_.GetWindow();
    out->Reshape(w.width, w.height, 3);
    std::copy(samples.begin(), samples.end(), out->pixels.begin());
  }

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

  void RenderHogel(HogelIndex, const glm::dvec3& p, ImageF* out, int slot,
                   HogelCounters* c) override {
    Scratch& s = scratch_[slot];
    Stopwatch trace;
    tracer_.Render(p, &s.window, &c->trace);
    c->trace_seconds += trace.Seconds();
    Stopwatch resample;
    resampler_.Apply(s.window, out, &s.rows);
    c->resample_seconds += resample.Seconds();
  }
  MethodReport Report() const override {
    MethodReport r;
    r.lines_per_hogel = tracer_.LinesPerHogel();
    r.traced_w = tracer_.GetWindow().width;
    r.traced_h = tracer_.GetWindow().height;
    r.table_bytes = resampler_.TableBytes();
    return r;
  }
  std::vector<glm::dvec3> SampleDirections() const override {
    return WindowDirections(tracer_.GetWindow());
  }
  void FinishHogel(HogelIndex, const std::vector<float>& samples, ImageF* out, int slot,
                   HogelCounters* c) override {
    Scratch& s = scratch_[slot];
    const Window& w = tracer_.GetWindow();
    s.window.Reshape(w.width, w.height, 3);
    std::copy(samples.begin(), samples.end(), s.window.pixels.begin());
    Stopwatch resample;
    resampler_.Apply(s.window, out, &s.rows);
    c->resample_seconds += resample.Seconds();
  }

 private:
  struct Scratch {
    ImageF window;
    std::vector<float> rows;
  };
  WindowTracer tracer_;
  Resampler resampler_;
  std::vector<Scratch> scratch_;
};

// dpp: trace the selected isotropic samples, gather them into the printer window.
class DppMethod : public Method {
 public:
  DppMethod(const RayScene& scene, const Window& printer, const MethodOptions& o, int level,
            SampleSink* keep)
      : scene_(scene), printer_(printer), supersample_(std::max(1, o.supersample)), keep_(keep),
        scratch_(MaxWorkerSlots()) {
    Stopwatch watch;
    DirectionSet set(level);
    table_ = BuildDppTable(set, printer, o.kernel, o.selection, o.cone_half_angle_deg);
    // Directions in table order; with supersampling, sub-direction s of every sample in row s.
    const int n2 = supersample_ * supersample_;
    directions_.assign(size_t(n2), {});
    for (int64_t t : table_.triangles) {
      std::vector<glm::dvec3> pencil = PencilDirections(set, t, supersample_);
      for (int s = 0; s < n2; ++s) directions_[s].push_back(pencil[s]);
    }
    table_.build_seconds = watch.Seconds();
    if (keep_) {
      std::vector<double> solid_angles;
      for (int64_t t : table_.triangles) solid_angles.push_back(set.SolidAngle(t));
      keep_->BeginDirections(level, table_.triangles, WithoutSupersampling(set), solid_angles);
    }
  }

  void RenderHogel(HogelIndex h, const glm::dvec3& p, ImageF* out, int slot,
                   HogelCounters* c) override {
    Scratch& scratch = scratch_[slot];
    Stopwatch trace;
    TraceSamples(p, &scratch.samples, &c->trace);
    c->trace_seconds += trace.Seconds();
    FinishHogel(h, scratch.samples, out, slot, c);
  }

  // With supersampling, directions_[0] holds each pencil's first sub-direction, not its sample.
  std::vector<glm::dvec3> SampleDirections() const override { return directions_[0]; }

  void FinishHogel(HogelIndex h, const std::vector<float>& samples, ImageF* out, int slot,
                   HogelCounters* c) override {
    if (keep_) keep_->ConsumeSamples(h, samples);
    Stopwatch gather;
    Gather(samples, &scratch_[slot].vertices, out);
    c->resample_seconds += gather.Seconds();
  }

  MethodReport Report() const override {
    MethodReport r;
    r.lines_per_hogel = table_.Directions() * supersample_ * supersample_;
    r.traced_w = int(table_.Directions());
    r.traced_h = 1;
    r.table_bytes = table_.Bytes();
    r.table_seconds = table_.build_seconds;
    r.dpp_level = table_.level;
    r.directions = table_.Directions();
    r.directions_inside_window = table_.inside_window;
    r.directions_margin = table_.margin;
    r.cone_half_angle_deg = table_.cone_half_angle_deg;
    return r;
  }

 private:
  // Traces every selected direction (and sub-direction) in packets of 16 consecutive samples:
  // the hierarchical order keeps them neighbours on the sphere.
  void TraceSamples(const glm::dvec3& p, std::vector<float>* out, TraceCounters* counters) const {
    const size_t d = size_t(table_.Directions());
    out->assign(d * 3, 0.0f);
    const float weight = 1.0f / float(directions_.size());
    float* outs[16];
    for (const std::vector<glm::dvec3>& dirs : directions_) {
      for (size_t base = 0; base < d; base += 16) {
        const int lanes = int(std::min<size_t>(16, d - base));
        for (int k = 0; k < lanes; ++k) outs[k] = &(*out)[(base + k) * 3];
        TracePacket(scene_, p, &dirs[base], lanes, weight, outs, counters);
      }
    }
  }

  void Gather(const std::vector<float>& samples, std::vector<float>* vertices, ImageF* out) const {
    out->Reshape(printer_.width, printer_.height, 3);
    table_.Gather(samples.data(), vertices, out->pixels.data(),
                  size_t(printer_.width) * printer_.height);
  }

  std::vector<glm::dvec3> WithoutSupersampling(const DirectionSet& set) const {
    std::vector<glm::dvec3> d;
    for (int64_t t : table_.triangles) d.push_back(set.Sample(t));
    return d;
  }

  const RayScene& scene_;
  Window printer_;
  int supersample_;
  SampleSink* keep_;
  DppTable table_;
  std::vector<std::vector<glm::dvec3>> directions_;
  struct Scratch {
    std::vector<float> samples, vertices;
  };
  std::vector<Scratch> scratch_;
};

}  // namespace

std::vector<glm::dvec3> WindowDirections(const Window& w) {
  std::vector<glm::dvec3> dirs;
  dirs.reserve(size_t(w.width) * w.height);
  for (int r = 0; r < w.height; ++r)
    for (int c = 0; c < w.width; ++c) dirs.push_back(Window::Direction(w.PixelToTan(c, r)));
  return dirs;
}

int ResolveDppLevel(const MethodOptions& o, const Window& printer) {
  if (o.level >= 0) return o.level;
  return MatchLevel(Window{printer.tan_half_x, printer.tan_half_y, o.match_2pp_x, o.match_2pp_y});
}

std::unique_ptr<Method> Method::Create(const MethodOptions& o, const RayScene& scene,
                                       const Window& printer, SampleSink* keep) {
  switch (o.name) {
    case MethodKind::kDirect: return std::make_unique<DirectMethod>(scene, printer, o.supersample);
    case MethodKind::kTwoPlane: return std::make_unique<TwoPlaneMethod>(scene, printer, o);
    case MethodKind::kDpp: break;
  }
  const int level = ResolveDppLevel(o, printer);
  if (level < 0) {
    throw std::invalid_argument("no DPP level up to 9 has samples as fine as a pixel of a " +
                                std::to_string(o.match_2pp_x) + "x" +
                                std::to_string(o.match_2pp_y) + " 2PP window; give a level");
  }
  return std::make_unique<DppMethod>(scene, printer, o, level, keep);
}

}  // namespace hogel
