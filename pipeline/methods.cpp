#include <cmath>
#include <optional>
#include <stdexcept>

#include "common/parallel.h"
#include "common/stats.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/method.h"
#include "pipeline/resample.h"

namespace hogel {
namespace {

// Hands a w x h RGB image to `rows` band by band: `fill(y0, y1, out)` computes rows [y0, y1)
// into `out`, timed as resampling; the sink's time is its own.
template <typename Fill>
void BandByBand(RowSink* rows, int w, int h, ImageF* band, HogelCounters* c, const Fill& fill) {
  rows->Begin(w, h, 3);
  for (int y0 = 0; y0 < h; y0 += kBandRows) {
    const int y1 = std::min(h, y0 + kBandRows);
    band->Reshape(w, y1 - y0, 3);
    Stopwatch watch;
    fill(y0, y1, band->pixels.data());
    c->resample_seconds += watch.Seconds();
    rows->Rows(y0, *band);
  }
}

// The traced window and lines of a method's report: its footprint's (MethodFootprint).
MethodReport ReportOf(const Footprint& f) {
  MethodReport r;
  r.lines_per_hogel = f.samples_per_hogel;
  r.traced_w = f.traced_w;
  r.traced_h = f.traced_h;
  return r;
}

// direct: the window tracer at the printer's resolution.
class DirectMethod : public Method {
 public:
  DirectMethod(const RayScene& scene, const Window& printer, const MethodOptions& o)
      : tracer_(scene, printer, o.supersample), footprint_(MethodFootprint(o, printer)) {}

  void RenderHogel(HogelIndex, const glm::dvec3& p, ImageF* out, int, HogelCounters* c,
                   ImageF* depth) override {
    Stopwatch watch;
    tracer_.Render(p, out, &c->trace, depth);
    c->trace_seconds += watch.Seconds();
  }
  MethodReport Report() const override { return ReportOf(footprint_); }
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
  Footprint footprint_;
};

// The depth filter and kernel: the printer pixels at depth edges traced on their own lines.
void TraceEdges(const WindowTracer& printer, const glm::dvec3& p,
                const std::vector<uint32_t>& edges, ImageF* out, ImageF* depth, HogelCounters* c) {
  if (edges.empty()) return;
  Stopwatch watch;
  printer.RenderPixels(p, edges, out, &c->trace, depth);
  c->trace_seconds += watch.Seconds();
  c->edge_pixels += int64_t(edges.size());
}

// The traced window: M x N over the printer's extent, and with a margin m the (M + 2m) x (N + 2m)
// window over the extent grown by m pixels on every side (the same pixel centres plus a ring).
Window TracedWindow(const Window& printer, const MethodOptions& o) {
  const int m = TwoPlaneMargin(o);
  return Window{printer.tan_half_x * (o.window_x + 2 * m) / o.window_x,
                printer.tan_half_y * (o.window_y + 2 * m) / o.window_y, o.window_x + 2 * m,
                o.window_y + 2 * m};
}

// 2pp: trace the M x N front window, then resample it to the printer window.
class TwoPlaneMethod : public Method {
 public:
  TwoPlaneMethod(const RayScene& scene, const Window& printer, const MethodOptions& o)
      : tracer_(scene, TracedWindow(printer, o), o.supersample),
        printer_tracer_(scene, printer, o.supersample, /*max_table_lines=*/0),  // RenderPixels only
        table_watch_(),
        resampler_(o.window_x + 2 * TwoPlaneMargin(o), o.window_y + 2 * TwoPlaneMargin(o),
                   printer.width, printer.height, o.filter, TwoPlaneMargin(o)),
        table_seconds_(table_watch_.Seconds()),
        corrected_(o.filter == Filter::kDepth),
        // The largest angle between two bilinear taps: the diagonal of the window's central pixel
        // (the widest; toward the borders, where pixels subtend less, the rule is more lenient).
        span_(std::sqrt(2.0) * 2 *
              std::max(printer.tan_half_x / o.window_x, printer.tan_half_y / o.window_y)),
        footprint_(MethodFootprint(o, printer)),
        scratch_(MaxWorkerSlots()) {}

  void RenderHogel(HogelIndex, const glm::dvec3& p, ImageF* out, int slot, HogelCounters* c,
                   ImageF* depth) override {
    Scratch& s = scratch_[slot];
    TraceWindow(p, s, c, corrected_ || depth);
    Stopwatch resample;
    resampler_.Apply(s.window, out, &s.rows);
    if (depth) resampler_.ApplyNearest(s.window_depth, depth);
    s.edges.clear();
    if (corrected_) resampler_.DepthEdges(s.window_depth, span_, &s.edges);
    c->resample_seconds += resample.Seconds();
    TraceEdges(printer_tracer_, p, s.edges, out, depth, c);
  }
  void RenderRows(HogelIndex h, const glm::dvec3& p, RowSink* rows, int slot, HogelCounters* c,
                  ImageF* depth) override {
    if (corrected_) return Method::RenderRows(h, p, rows, slot, c, depth);
    Scratch& s = scratch_[slot];
    TraceWindow(p, s, c, depth != nullptr);
    Stopwatch resample;
    resampler_.Horizontal(s.window, &s.rows);
    if (depth) resampler_.ApplyNearest(s.window_depth, depth);
    c->resample_seconds += resample.Seconds();
    BandByBand(rows, resampler_.DestinationWidth(), resampler_.DestinationHeight(), &s.band, c,
               [&](int y0, int y1, float* out) { resampler_.Vertical(s.rows, 3, y0, y1, out); });
  }
  MethodReport Report() const override {
    MethodReport r = ReportOf(footprint_);
    r.table_bytes = resampler_.TableBytes();
    r.table_seconds = table_seconds_;
    r.table_source = TableSource::kBuilt;  // separable taps: microseconds, not worth a file
    return r;
  }
  std::vector<glm::dvec3> SampleDirections() const override {
    return WindowDirections(tracer_.GetWindow());
  }
  void FinishHogel(HogelIndex, const std::vector<float>& samples, ImageF* out, int slot,
                   HogelCounters* c) override {
    if (corrected_) throw std::logic_error("the depth filter traces each hogel's own lines");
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
    ImageF window, window_depth, band;
    std::vector<float> rows;
    std::vector<uint32_t> edges;  // depth filter: printer pixels traced themselves
  };
  // The traced window into s.window (and its depths into s.window_depth when asked).
  void TraceWindow(const glm::dvec3& p, Scratch& s, HogelCounters* c, bool depth) const {
    Stopwatch trace;
    tracer_.Render(p, &s.window, &c->trace, depth ? &s.window_depth : nullptr);
    c->trace_seconds += trace.Seconds();
  }
  WindowTracer tracer_;
  WindowTracer printer_tracer_;  // depth filter: the printer pixels at edges
  Stopwatch table_watch_;        // started just before resampler_ is built (member order)
  Resampler resampler_;
  double table_seconds_;
  bool corrected_;
  double span_;
  Footprint footprint_;
  std::vector<Scratch> scratch_;
};

// dpp: trace the selected isotropic samples, gather them into the printer window.
class DppMethod : public Method {
 public:
  DppMethod(const RayScene& scene, const Window& printer, const MethodOptions& o, int frequency,
            SampleSink* keep, TableCache* cache)
      : scene_(scene),
        printer_(printer),
        options_(o),
        supersample_(std::max(1, o.supersample)),
        keep_(keep),
        corrected_(o.kernel == DppKernel::kDepth),
        printer_tracer_(scene, printer, o.supersample, /*max_table_lines=*/0),  // RenderPixels only
        scratch_(MaxWorkerSlots()) {
    Stopwatch watch;
    const DirectionSet set = DirectionSet::AtFrequency(frequency);
    // The largest angle between two samples a pixel blends (its triangle, the neighbour and the
    // ring of a vertex): about three sample spacings at the set's largest sample.
    span_ = 3 * std::sqrt(set.MaxSolidAngle());
    table_ = FindOrBuildDppTable(set, printer, o.kernel, o.selection, o.cone_half_angle_deg, cache,
                                 &table_source_);
    if (o.adaptive.Enabled()) {
      const Bounds& box = scene.Box();
      adaptive_.emplace(set, table_.triangles, o.adaptive.max_level - o.adaptive.CoarseLevel(),
                        o.adaptive.tolerance, supersample_,
                        box.Empty() ? 1.0 : glm::length(box.hi - box.lo));
    }
    // The lines in packets of 16, sample by sample in table order and, with supersampling, the
    // n^2 sub-directions of each sample's pencil one after another: a packet covers one sample's
    // pencil or a few neighbouring ones, as coherent as 2PP's sub-pixels. Each sample still adds
    // its sub-directions in their order, so the sums are the same as tracing them one pass each.
    // Adaptive DPP packs its own lines level by level (pipeline/adaptive_dpp.h).
    const size_t n2 = size_t(supersample_) * supersample_;
    lines_ = adaptive_ ? 0 : size_t(table_.Directions()) * n2;
    packets_.resize((lines_ + 15) / 16);
    size_t line = 0;
    for (int64_t t : table_.triangles) {
      const std::vector<glm::dvec3> pencil = PencilDirections(set, t, supersample_);
      first_directions_.push_back(pencil[0]);
      if (adaptive_) continue;
      for (const glm::dvec3& d : pencil) {
        packets_[line / 16].Set(int(line % 16), d);
        ++line;
      }
    }
    for (; line < packets_.size() * 16; ++line)
      packets_[line / 16].Set(int(line % 16), glm::dvec3(0, 0, 1));
    table_.build_seconds = watch.Seconds();
    if (keep_) {
      std::vector<double> solid_angles;
      for (int64_t t : table_.triangles) solid_angles.push_back(set.SolidAngle(t));
      keep_->BeginDirections(frequency, table_.triangles, WithoutSupersampling(set), solid_angles);
    }
  }

  void RenderHogel(HogelIndex h, const glm::dvec3& p, ImageF* out, int slot, HogelCounters* c,
                   ImageF* depth) override {
    Scratch& s = scratch_[slot];
    const bool need_depth = corrected_ || depth;
    Trace(p, s, c, need_depth);
    Finish(h, s.samples, out, slot, c, adaptive_ ? &s.leaves : nullptr);
    if (!need_depth) return;
    Stopwatch gather;
    const size_t pixels = size_t(printer_.width) * printer_.height;
    if (depth) GatherDepth(s, depth);
    s.edges.clear();
    if (corrected_) {
      for (size_t i = 0; i < pixels; ++i) {
        s.taps.clear();
        table_.SamplesOf(i, &s.taps);
        s.tap_depths.clear();
        for (uint32_t t : s.taps) s.tap_depths.push_back(s.depth[t]);
        if (!OneSurface(s.tap_depths.data(), int(s.tap_depths.size()), span_))
          s.edges.push_back(uint32_t(i));
      }
    }
    c->resample_seconds += gather.Seconds();
    TraceEdges(printer_tracer_, p, s.edges, out, depth, c);
  }

  void RenderRows(HogelIndex h, const glm::dvec3& p, RowSink* rows, int slot, HogelCounters* c,
                  ImageF* depth) override {
    if (corrected_) return Method::RenderRows(h, p, rows, slot, c, depth);
    Scratch& s = scratch_[slot];
    Trace(p, s, c, depth != nullptr);
    if (keep_) keep_->ConsumeSamples(h, s.samples, adaptive_ ? &s.leaves : nullptr);
    Stopwatch gather;
    table_.PrepareGather(s.samples.data(), &s.vertices);
    if (depth) GatherDepth(s, depth);
    c->resample_seconds += gather.Seconds();
    const int w = printer_.width;
    BandByBand(rows, w, printer_.height, &s.band, c, [&](int y0, int y1, float* out) {
      table_.GatherPixels(s.vertices, size_t(y0) * w, size_t(y1 - y0) * w, out);
    });
  }

  // With supersampling, each pencil's first sub-direction, not its sample.
  std::vector<glm::dvec3> SampleDirections() const override { return first_directions_; }

  void FinishHogel(HogelIndex h, const std::vector<float>& samples, ImageF* out, int slot,
                   HogelCounters* c) override {
    if (corrected_) throw std::logic_error("the depth kernel traces each hogel's own lines");
    if (adaptive_) throw std::logic_error("adaptive DPP traces each hogel's own lines");
    Finish(h, samples, out, slot, c, nullptr);
  }

  MethodReport Report() const override {
    MethodReport r = ReportOf(MethodFootprint(options_, printer_, table_.Directions()));
    r.table_bytes = table_.Bytes();
    r.table_seconds = table_.build_seconds;
    r.table_source = table_source_;
    r.dpp_frequency = table_.frequency;
    r.directions = table_.Directions();
    r.directions_inside_window = table_.inside_window;
    r.directions_margin = table_.margin;
    r.cone_half_angle_deg = table_.cone_half_angle_deg;
    return r;
  }

 private:
  struct Scratch {
    std::vector<float> samples, vertices, depth, tap_depths;
    std::vector<uint32_t> taps, edges;
    AdaptiveSampler::Scratch adaptive;
    SampleLeaves leaves;
    ImageF band;
  };

  // Traces every selected direction (and sub-direction) in packets of 16 consecutive samples:
  // the hierarchical order keeps them neighbours on the sphere.
  // With `depth`, each sample's depth: the nearest of its pencil's sub-directions'.
  void TraceSamples(const glm::dvec3& p, std::vector<float>* out, std::vector<float>* depth,
                    TraceCounters* counters) const {
    const size_t d = size_t(table_.Directions());
    out->assign(d * 3, 0.0f);
    if (depth) depth->assign(d, kBackgroundDepth);
    const size_t n2 = size_t(supersample_) * supersample_;
    const float weight = 1.0f / float(n2);
    float* outs[16];
    float* depth_outs[16];
    size_t sample = 0, sub = 0;  // of the next line: lines run sample by sample, n2 each
    for (size_t base = 0; base < lines_; base += 16) {
      const int lanes = int(std::min<size_t>(16, lines_ - base));
      for (int k = 0; k < lanes; ++k) {
        outs[k] = &(*out)[sample * 3];
        if (depth) depth_outs[k] = &(*depth)[sample];
        if (++sub == n2) {
          sub = 0;
          ++sample;
        }
      }
      TracePacket(scene_, p, packets_[base / 16], lanes, weight, outs, counters,
                  depth ? depth_outs : nullptr);
    }
  }

  // The hogel's samples into s.samples (adaptive: and its leaves), with their depths when asked.
  void Trace(const glm::dvec3& p, Scratch& s, HogelCounters* c, bool depth) const {
    Stopwatch trace;
    if (adaptive_) {
      adaptive_->Trace(scene_, p, &s.adaptive, &s.samples, depth ? &s.depth : nullptr, &s.leaves,
                       &c->trace, &c->adaptive);
    } else {
      TraceSamples(p, &s.samples, depth ? &s.depth : nullptr, &c->trace);
    }
    c->trace_seconds += trace.Seconds();
  }

  // The depth image: per printer pixel, the depth of the sample whose pencil holds it.
  void GatherDepth(const Scratch& s, ImageF* depth) const {
    depth->Reshape(printer_.width, printer_.height, 1);
    const size_t pixels = size_t(printer_.width) * printer_.height;
    for (size_t i = 0; i < pixels; ++i) depth->pixels[i] = s.depth[table_.Containing(i)];
  }

  void Finish(HogelIndex h, const std::vector<float>& samples, ImageF* out, int slot,
              HogelCounters* c, const SampleLeaves* leaves) {
    if (keep_) keep_->ConsumeSamples(h, samples, leaves);
    Stopwatch gather;
    Gather(samples, &scratch_[slot].vertices, out);
    c->resample_seconds += gather.Seconds();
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
  MethodOptions options_;
  int supersample_;
  SampleSink* keep_;
  bool corrected_;
  WindowTracer printer_tracer_;  // depth kernel: the printer pixels at edges
  double span_;
  TableSource table_source_ = TableSource::kNone;
  DppTable table_;
  std::optional<AdaptiveSampler> adaptive_;
  size_t lines_ = 0;                          // D x supersample^2
  std::vector<LaneDirs> packets_;             // lines_ directions, 16 per packet (see above)
  std::vector<glm::dvec3> first_directions_;  // per sample, its pencil's first direction
  std::vector<Scratch> scratch_;
};

}  // namespace

void Method::RenderRows(HogelIndex h, const glm::dvec3& p, RowSink* rows, int slot,
                        HogelCounters* c, ImageF* depth) {
  thread_local ImageF whole;
  RenderHogel(h, p, &whole, slot, c, depth);
  rows->Begin(whole.width, whole.height, whole.channels);
  rows->Rows(0, whole);
}

int TwoPlaneMargin(const MethodOptions& o) {
  return o.name == MethodKind::kTwoPlane && o.filter == Filter::kDepth ? 1 : 0;
}

std::vector<glm::dvec3> WindowDirections(const Window& w) {
  std::vector<glm::dvec3> dirs;
  dirs.reserve(size_t(w.width) * w.height);
  for (int r = 0; r < w.height; ++r)
    for (int c = 0; c < w.width; ++c) dirs.push_back(Window::Direction(w.PixelToTan(c, r)));
  return dirs;
}

Footprint MethodFootprint(const MethodOptions& o, const Window& printer, int64_t dpp_directions) {
  Footprint f;
  const int64_t printer_px = int64_t(printer.width) * printer.height;
  switch (o.name) {
    case MethodKind::kDirect:
      f.traced_w = printer.width;
      f.traced_h = printer.height;
      break;
    case MethodKind::kTwoPlane: {
      const Window traced = TracedWindow(printer, o);
      f.traced_w = traced.width;
      f.traced_h = traced.height;
      f.traces_edges = o.filter == Filter::kDepth;
      break;
    }
    case MethodKind::kDpp: {
      const int n = std::max(1, ResolveDppFrequency(o, printer));
      if (dpp_directions < 0) {
        // Without the table: the window's solid angle over the mean sample size, plus a margin,
        // and at most 6 per printer pixel: a set finer than the pixels keeps only the samples
        // some pixel's taps read (measured: 6.0 per pixel on the 64 x 48 test printer at
        // frequencies 256 and 512, where the solid angle says 13 and 52).
        const double mean = 4 * M_PI / double(DirectionSet::TriangleCount(n));
        const double fov_x = 2 * std::atan(printer.tan_half_x) * 180 / M_PI;
        const double fov_y = 2 * std::atan(printer.tan_half_y) * 180 / M_PI;
        dpp_directions = std::min(int64_t(1.3 * ExactWindowSolidAngle(fov_x, fov_y) / mean) + 1,
                                  6 * printer_px);
      }
      f.traced_w = int(dpp_directions);
      f.traced_h = 1;
      f.traces_edges = o.kernel == DppKernel::kDepth;
      break;
    }
  }
  const int64_t samples = int64_t(f.traced_w) * f.traced_h;
  f.samples_per_hogel = samples * o.supersample * o.supersample;
  f.thread_bytes = samples * 3 * 4;
  if (o.name == MethodKind::kTwoPlane)
    f.thread_bytes += int64_t(printer.width) * o.window_y * 3 * 4;
  if (o.name == MethodKind::kDpp) {
    // A sample and a solid angle per triangle of the set (32 bytes), up to 6 taps of 8 bytes per
    // printer pixel, and 24 bytes per selected line.
    f.table_bytes = DirectionSet::TriangleCount(std::max(1, ResolveDppFrequency(o, printer))) * 32 +
                    printer_px * 6 * 8 + f.samples_per_hogel * 24;
  }
  return f;
}

int ResolveDppFrequency(const MethodOptions& o, const Window& printer) {
  if (o.adaptive.Enabled()) return 1 << o.adaptive.max_level;
  if (o.frequency > 0) return o.frequency;
  return MatchFrequency(printer.WithPixels(o.match_2pp_x, o.match_2pp_y));
}

std::unique_ptr<Method> Method::Create(const MethodOptions& o, const RayScene& scene,
                                       const Window& printer, SampleSink* keep, TableCache* cache) {
  switch (o.name) {
    case MethodKind::kDirect:
      return std::make_unique<DirectMethod>(scene, printer, o);
    case MethodKind::kTwoPlane:
      return std::make_unique<TwoPlaneMethod>(scene, printer, o);
    case MethodKind::kDpp:
      break;
  }
  const int frequency = ResolveDppFrequency(o, printer);
  if (frequency < 0) {
    throw std::invalid_argument(
        "no DPP frequency up to " + std::to_string(DirectionSet::kMaxFrequency) +
        " has samples as fine as a pixel of a " + std::to_string(o.match_2pp_x) + "x" +
        std::to_string(o.match_2pp_y) + " 2PP window; give a frequency");
  }
  return std::make_unique<DppMethod>(scene, printer, o, frequency, keep, cache);
}

}  // namespace hogel
