#include "jobs/method_planner.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "common/parallel.h"
#include "common/srgb.h"
#include "common/stats.h"
#include "common/text.h"
#include "jobs/scene_setup.h"
#include "pipeline/method.h"
#include "pipeline/viewer_model.h"
#include "pipeline/window_tracer.h"
#include "printers/profile.h"
#include "scene/mesh_simplify.h"

namespace hogel {
namespace {

constexpr int kProxyLatticeSide = 16;  // the detail proxy looks at up to 16 x 16 hogels
constexpr int kProxyDivisor = 16;      // through a window of W/16 x H/16 lines each
constexpr int kDetailHogels = 24;      // the sample: the 12 of most detail ...
constexpr int kLatticeSide = 4;        // ... and up to 4 x 4 spread over the rest
constexpr int kLadderSteps = 10;
constexpr PlannerFamily kSearchOrder[] = {
    PlannerFamily::kTwoPlaneLanczos, PlannerFamily::kDppLinear, PlannerFamily::kTwoPlaneDepth,
    PlannerFamily::kDppDepth, PlannerFamily::kDppAdaptive};  // d = 2^(i/2), i = 10 (1/32) .. 1
constexpr int kAdaptiveLevels[] = {4, 5, 6, 7, 8, 9};     // adaptive DPP's finest levels

std::string Name(const MethodOptions& m, PlannerFamily f) {
  const bool dpp = m.name == MethodKind::kDpp;
  const int x = dpp ? m.match_2pp_x : m.window_x, y = dpp ? m.match_2pp_y : m.window_y;
  if (f == PlannerFamily::kDirect)
    return m.supersample > 1 ? "direct-ss" + std::to_string(m.supersample) : "direct";
  if (f == PlannerFamily::kDppAdaptive)
    return Printf("dpp-adaptive-%d-t%g", 1 << m.adaptive.max_level, m.adaptive.tolerance);
  return std::string(dpp ? "dpp-match-" : "2pp-") + std::to_string(x) + "x" + std::to_string(y) +
         "-" + std::string(dpp ? NameOf(m.kernel) : NameOf(m.filter));
}

// The family's ladder, coarse to fine; DPP rungs finer than frequency 512 are left out.
std::vector<PlannerCandidate> Ladder(PlannerFamily f, const MethodOptions& defaults,
                                     const Window& printer) {
  std::vector<PlannerCandidate> out;
  if (f == PlannerFamily::kDirect) {  // every printer pixel, then 2 x 2 and 4 x 4 lines each
    for (int supersample : {1, 2, 4}) {
      MethodOptions m = defaults;
      m.name = MethodKind::kDirect;
      m.supersample = supersample;
      out.push_back({Name(m, f), f, int(out.size()), m});
    }
    return out;
  }
  if (f == PlannerFamily::kDppAdaptive) {
    for (int level : kAdaptiveLevels) {
      MethodOptions m = defaults;
      m.name = MethodKind::kDpp;
      m.kernel = DppKernel::kLinear;
      m.adaptive = AdaptiveOptions{level, -1, kPlannerAdaptiveTolerance};
      out.push_back({Name(m, f), f, int(out.size()), m});
    }
    return out;
  }
  for (int i = kLadderSteps; i >= 1; --i) {
    const double d = std::pow(2.0, i / 2.0);
    const int x = std::max(2, int(std::lround(printer.width / d)));
    const int y = std::max(2, int(std::lround(printer.height / d)));
    MethodOptions m = defaults;
    if (f == PlannerFamily::kTwoPlaneLanczos || f == PlannerFamily::kTwoPlaneDepth) {
      m.name = MethodKind::kTwoPlane;
      m.window_x = x;
      m.window_y = y;
      m.filter = f == PlannerFamily::kTwoPlaneDepth ? Filter::kDepth : Filter::kLanczos3;
    } else {
      m.name = MethodKind::kDpp;
      m.frequency = -1;
      m.match_2pp_x = x;
      m.match_2pp_y = y;
      m.kernel = f == PlannerFamily::kDppDepth ? DppKernel::kDepth : DppKernel::kLinear;
      if (ResolveDppFrequency(m, printer) < 0) continue;
    }
    if (!out.empty() && out.back().method == m) continue;  // a tiny printer: equal rungs
    out.push_back({Name(m, f), f, int(out.size()), m});
  }
  return out;
}

// Evenly spread hogels: up to `side` per axis (at most the grid's), each at its cell's centre.
std::vector<HogelIndex> Lattice(const HogelGrid& g, int side) {
  std::vector<HogelIndex> out;
  const int nx = std::min(side, g.nx), ny = std::min(side, g.ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      out.push_back({int((i + 0.5) * g.nx / nx), int((j + 0.5) * g.ny / ny)});
    }
  return out;
}

// The proxy of how much coarse sampling loses through hogel h: a window of 1/16 of the printer's
// pixels per axis traced from its centre and read bilinearly at the printed pixels the views read,
// against the floor at one line per pixel, in squared sRGB error per eye; and the floor at one
// line per pixel against ground truth, per eye.
struct Proxy {
  std::vector<double> pf, ft;  // per eye
};
Proxy DetailProxy(const RayScene& scene, const WindowTracer& tracer, const ViewerModel& m,
                  int levels, HogelIndex h, TraceCounters* window_lines, int64_t* lines) {
  const Window& w = m.window;
  const Window& coarse = tracer.GetWindow();
  ImageF traced;
  TraceCounters counters;
  tracer.Render(m.grid.Center(h.col, h.row), &traced, &counters);
  // Both windows are uniform in the tangent plane over the same angles: pixel centres map
  // linearly.
  const double sx = double(coarse.width) / w.width, sy = double(coarse.height) / w.height;
  auto pixel = [&](int x, int y, float* out) {
    const BilinearTaps t =
        Taps(coarse.width, coarse.height, glm::dvec2((x + 0.5) * sx - 0.5, (y + 0.5) * sy - 0.5));
    const float* a = traced.Pixel(t.x0, t.y0);
    const float* b = traced.Pixel(t.x1, t.y0);
    const float* c = traced.Pixel(t.x0, t.y1);
    const float* d = traced.Pixel(t.x1, t.y1);
    for (int i = 0; i < 3; ++i) out[i] = QuantizeLikeFiles(BilinearMix(t, a, b, c, d, i), levels);
  };
  std::vector<float> proxy(m.BlockFloats()), floor(m.BlockFloats()), truth(m.BlockFloats());
  ViewBlock(m, w, h.col, h.row, pixel, proxy.data());
  FloorBlock(scene, m, h.col, h.row, 1, levels, floor.data(), lines);
  TruthBlock(scene, m, h.col, h.row, truth.data());
  *lines += counters.traced + counters.culled + int64_t(truth.size() / 3);
  window_lines->Add(counters);
  Proxy out;
  const size_t per_eye = proxy.size() / m.pupils.size();
  for (size_t e = 0; e < m.pupils.size(); ++e) {
    out.pf.push_back(SrgbSquaredError(&proxy[e * per_eye], &floor[e * per_eye], per_eye));
    out.ft.push_back(SrgbSquaredError(&floor[e * per_eye], &truth[e * per_eye], per_eye));
  }
  return out;
}

// The sample, in two strata of a lattice of up to 16 x 16 hogels: the kDetailHogels of largest
// proxy error, taken eye by eye in turn (each eye's worst, then each eye's second worst, ...), and
// up to kLatticeSide^2 spread evenly over the rest. The rest's squared errors are estimated by
// ratio to the proxy, which is known for every lattice hogel: per eye, the sampled rest's error
// times (the whole rest's proxy / the sampled rest's proxy), the print's error against the floor
// by the proxy's, the floor's against truth by the one-line floor's.
void PickSample(const RayScene& scene, const ViewerModel& m, int levels, PlannerResult* r) {
  const std::vector<HogelIndex> lattice = Lattice(m.grid, kProxyLatticeSide);
  const Window& w = m.window;
  const WindowTracer tracer(
      scene,
      w.WithPixels(std::max(2, w.width / kProxyDivisor), std::max(2, w.height / kProxyDivisor)), 1);
  std::vector<Proxy> proxy(lattice.size());
  struct Slot {
    int64_t lines = 0;
    TraceCounters window;
  };
  std::vector<Slot> slots(MaxWorkerSlots());
  ParallelFor(lattice.size(), 1, [&](size_t begin, size_t end, int slot) {
    for (size_t i = begin; i < end; ++i)
      proxy[i] = DetailProxy(scene, tracer, m, levels, lattice[i], &slots[size_t(slot)].window,
                             &slots[size_t(slot)].lines);
  });
  TraceCounters window;
  for (const Slot& s : slots) {
    r->prepass_lines += s.lines;
    window.Add(s.window);
  }
  const double cast = double(window.traced + window.culled);
  r->traced_fraction = cast > 0 ? double(window.traced) / cast : 1.0;
  r->hit_fraction = cast > 0 ? double(window.hits) / cast : 1.0;
  const size_t eyes = m.pupils.size();
  std::vector<std::vector<size_t>> by_eye(eyes);  // lattice indices, worst first
  for (size_t e = 0; e < eyes; ++e) {
    for (size_t i = 0; i < lattice.size(); ++i) by_eye[e].push_back(i);
    std::stable_sort(by_eye[e].begin(), by_eye[e].end(),
                     [&](size_t a, size_t b) { return proxy[a].pf[e] > proxy[b].pf[e]; });
  }
  auto take = [&](size_t i, SampledHogel s) {
    s.hogel = lattice[i];
    r->sample.push_back(std::move(s));
  };
  const size_t detail = std::min<size_t>(kDetailHogels, lattice.size());
  std::vector<bool> taken(lattice.size(), false);
  size_t count = 0;
  for (size_t rank = 0; rank < lattice.size() && count < detail; ++rank)
    for (size_t e = 0; e < eyes && count < detail; ++e) {
      const size_t i = by_eye[e][rank];
      if (taken[i] || !(proxy[i].pf[e] > 0)) continue;
      taken[i] = true;
      ++count;
      const std::vector<double> ones(eyes, 1.0);
      take(i, {{}, SampleStratum::kDetail, ones, ones, 1.0});
    }
  // The rest, spread evenly: every (rest / wanted)-th of them in lattice order.
  std::vector<size_t> rest;
  for (size_t i = 0; i < lattice.size(); ++i)
    if (!taken[i]) rest.push_back(i);
  const size_t wanted = std::min<size_t>(rest.size(), size_t(kLatticeSide) * kLatticeSide);
  std::vector<size_t> picked;
  for (size_t k = 0; k < wanted; ++k)
    picked.push_back(rest[size_t((k + 0.5) * double(rest.size()) / double(wanted))]);
  std::vector<double> wpf(eyes), wft(eyes);
  for (size_t e = 0; e < eyes; ++e) {
    double all_pf = 0, all_ft = 0, some_pf = 0, some_ft = 0;
    for (size_t i : rest) all_pf += proxy[i].pf[e], all_ft += proxy[i].ft[e];
    for (size_t i : picked) some_pf += proxy[i].pf[e], some_ft += proxy[i].ft[e];
    const double share = picked.empty() ? 0 : double(rest.size()) / double(picked.size());
    wpf[e] = some_pf > 0 ? all_pf / some_pf : share;
    wft[e] = some_ft > 0 ? all_ft / some_ft : share;
  }
  for (size_t i : picked)
    take(i, {{}, SampleStratum::kSpread, wpf, wft, double(rest.size()) / double(picked.size())});
}

// The sample's truth and floor, and per hogel and eye the floor's squared error against truth.
struct Baseline {
  ViewerModel model;
  int levels = 255;
  std::vector<std::vector<float>> floor;   // per sampled hogel, its block
  std::vector<std::vector<double>> se_ft;  // per sampled hogel, per eye
};

double MeanPsnr(const std::vector<std::vector<double>>& se, size_t floats_per_eye) {
  if (se.empty()) return 0;
  double sum = 0;
  const size_t eyes = se.front().size();
  for (size_t e = 0; e < eyes; ++e) {
    double total = 0;
    for (const std::vector<double>& h : se) total += h[e];
    sum += PsnrOfSquaredError(total, floats_per_eye * se.size());
  }
  return sum / double(eyes);
}

// The viewer model the planner measures with: the probe eyes, 8 x 8 view pixels a hogel.
ViewerModel PlannerModel(const Job& job) {
  const HogelGrid g{job.hogels_x, job.hogels_y, job.printer.hogel_pitch_mm};
  const Window printer = PrinterWindow(job.printer);
  ViewerModel m{g, printer, 8, {}};
  for (const glm::dvec3& e : ProbeEyes(g, printer)) m.pupils.push_back({e});
  return m;
}

int FileLevels(const Job& job) {
  return TraitsOf(job.output.format).linear_half ? 0 : (1 << job.output.bit_depth) - 1;
}

Baseline MeasureBaseline(const RayScene& scene, const ViewerModel& model, int levels,
                         PlannerResult* r) {
  Baseline b;
  b.model = model;
  b.levels = levels;
  const size_t n = r->sample.size(), floats = b.model.BlockFloats();
  const size_t per_eye = floats / b.model.pupils.size();
  std::vector<std::vector<float>> truth(n, std::vector<float>(floats));
  ParallelFor(n, 1, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i)
      TruthBlock(scene, b.model, r->sample[i].hogel.col, r->sample[i].hogel.row, truth[i].data());
  });
  std::atomic<int64_t> lines{int64_t(n * floats / 3)};
  const FloorConvergence c = ConvergeFloor([&](int s) {
    b.floor.assign(n, std::vector<float>(floats));
    b.se_ft.assign(n, std::vector<double>(b.model.pupils.size()));
    ParallelFor(n, 1, [&](size_t begin, size_t end, int) {
      int64_t count = 0;
      for (size_t i = begin; i < end; ++i) {
        const HogelIndex h = r->sample[i].hogel;
        FloorBlock(scene, b.model, h.col, h.row, s, b.levels, b.floor[i].data(), &count);
        for (size_t e = 0; e < b.model.pupils.size(); ++e)
          b.se_ft[i][e] =
              SrgbSquaredError(&b.floor[i][e * per_eye], &truth[i][e * per_eye], per_eye);
      }
      lines += count;
    });
    return MeanPsnr(b.se_ft, per_eye);
  });
  r->floor_supersample = c.supersample;
  r->floor_converged = c.converged;
  r->prepass_lines += lines;
  return b;
}

// What rendering a candidate on the sample gave: per hogel and eye its squared error against the
// floor, and per hogel the work it did.
struct Rendered {
  std::vector<std::vector<double>> se_pf;
  std::vector<HogelCounters> work;  // per sampled hogel
  int64_t lines_per_hogel = 0;      // the method's own count (DPP: its table's selection)
};

Rendered RenderOnSample(const RayScene& scene, const Job& job, const Baseline& b,
                        const PlannerCandidate& c, const std::vector<SampledHogel>& sample,
                        TableCache* cache) {
  const Window printer = PrinterWindow(job.printer);
  const std::unique_ptr<Method> method = Method::Create(c.method, scene, printer, nullptr, cache);
  const size_t floats = b.model.BlockFloats(), eyes = b.model.pupils.size();
  const size_t per_eye = floats / eyes;
  Rendered out;
  out.lines_per_hogel = method->Report().lines_per_hogel;
  out.se_pf.assign(sample.size(), std::vector<double>(eyes));
  out.work.assign(sample.size(), {});
  struct Slot {
    ImageF image;
    std::vector<float> block;
  };
  std::vector<Slot> slots(MaxWorkerSlots());
  ParallelFor(sample.size(), 1, [&](size_t begin, size_t end, int slot_index) {
    Slot& slot = slots[slot_index];
    slot.block.resize(floats);
    for (size_t i = begin; i < end; ++i) {
      const HogelIndex h = sample[i].hogel;
      method->RenderHogel(h, b.model.grid.Center(h.col, h.row), &slot.image, slot_index,
                          &out.work[i]);
      PrintedBlock(b.model, slot.image, b.levels, h.col, h.row, slot.block.data());
      for (size_t e = 0; e < eyes; ++e)
        out.se_pf[i][e] =
            SrgbSquaredError(&slot.block[e * per_eye], &b.floor[i][e * per_eye], per_eye);
    }
  });
  return out;
}

// The cost over the floor from per-hogel, per-eye squared errors: per eye over all sampled
// hogels, and per hogel over all eyes.
void Score(const Rendered& got, const Baseline& b, const PlannerResult& r, PlannerMeasure* m) {
  const double target = r.target_db;
  const size_t n = got.se_pf.size(), eyes = b.model.pupils.size();
  double sum = 0;
  m->eye_min_db = m->hogel_min_db = std::numeric_limits<double>::infinity();
  m->eye_max_db = m->hogel_max_db = 0;
  for (size_t e = 0; e < eyes; ++e) {
    double pf = 0, ft = 0;
    for (size_t i = 0; i < n; ++i) {
      pf += r.sample[i].weight_pf[e] * got.se_pf[i][e];
      ft += r.sample[i].weight_ft[e] * b.se_ft[i][e];
    }
    const double db = CostOverFloorDb(pf, ft);
    sum += db;
    m->eye_min_db = std::min(m->eye_min_db, db);
    m->eye_max_db = std::max(m->eye_max_db, db);
  }
  for (size_t i = 0; i < n; ++i) {
    double pf = 0, ft = 0;
    for (size_t e = 0; e < eyes; ++e) {
      pf += got.se_pf[i][e];
      ft += b.se_ft[i][e];
    }
    const double db = CostOverFloorDb(pf, ft);
    m->hogel_min_db = std::min(m->hogel_min_db, db);
    m->hogel_max_db = std::max(m->hogel_max_db, db);
  }
  m->cost_db = eyes > 0 ? sum / double(eyes) : 0;
  m->feasible = m->cost_db <= kPlannerSafety * target;
}

// The coefficient of a printed pixel of candidate family f.
double PlannerCoefficients::*PixelCoefficient(PlannerFamily f) {
  switch (f) {
    case PlannerFamily::kTwoPlaneLanczos:
      return &PlannerCoefficients::pixel_lanczos_s;
    case PlannerFamily::kTwoPlaneDepth:
      return &PlannerCoefficients::pixel_depth_filter_s;
    case PlannerFamily::kDppLinear:
    case PlannerFamily::kDppAdaptive:
      return &PlannerCoefficients::pixel_dpp_linear_s;
    case PlannerFamily::kDppDepth:
      return &PlannerCoefficients::pixel_dpp_depth_s;
    case PlannerFamily::kDirect:
      break;
  }
  return nullptr;  // direct traces the printer's pixels themselves
}

// The traced and hitting lines a hogel of `m` casts (into m): a uniform method's are its lines
// (once rendered, the method's own count; before, its footprint, which estimates DPP's
// selection) times the shares of the proxy's lines that met the scene's bounds and a surface;
// adaptive DPP's are measured on the sample (`measured`: traced, hits per hogel), and before it
// is rendered the least it can trace — its coarse level — stands in.
struct LineCounts {
  double traced = -1, hits = -1;  // < 0: not measured
  int64_t lines_per_hogel = -1;   // < 0: not rendered
};
void CountLines(const Job& job, const PlannerResult& r, LineCounts measured, PlannerMeasure* m) {
  const PlannerCandidate& c = m->candidate;
  m->lines_per_hogel =
      measured.lines_per_hogel >= 0
          ? measured.lines_per_hogel
          : MethodFootprint(c.method, PrinterWindow(job.printer)).samples_per_hogel;
  if (c.family == PlannerFamily::kDppAdaptive && measured.traced >= 0) {
    m->traced_lines_per_hogel = measured.traced;
    m->hit_lines_per_hogel = measured.hits;
    return;
  }
  double lines = double(m->lines_per_hogel);
  if (c.family == PlannerFamily::kDppAdaptive) {
    const int steps = c.method.adaptive.max_level - c.method.adaptive.CoarseLevel();
    lines = double(m->lines_per_hogel >> (2 * steps));
  }
  m->traced_lines_per_hogel = lines * r.traced_fraction;
  m->hit_lines_per_hogel = lines * r.hit_fraction;
}

// Whole-grid thread seconds and samples from counted work: every count is exact or measured on
// the sample.
void Predict(const Job& job, const PlannerResult& r, const RayScene& scene, LineCounts measured,
             PlannerMeasure* m) {
  CountLines(job, r, measured, m);
  m->triangles = scene.Triangles();
  const double hogels = double(job.hogels_x) * job.hogels_y;
  m->predicted_s = hogels * PlannerSeconds(HogelWork(*m, job), r.coefficients) +
                   PlannerSeconds(RunWork(*m, job, r.triangles), r.coefficients);
  m->predicted_samples = hogels * (m->traced_lines_per_hogel + m->edge_lines_per_hogel);
}

// The planner's state while it searches.
struct Search {
  const RayScene& scene;
  const Job& job;
  const Baseline& baseline;
  TableCache* cache;
  PlannerResult* r;
  std::map<std::string, size_t> done;  // candidate name -> index in r->tried

  // Renders and scores `c` once; later calls return the same measure.
  const PlannerMeasure& Measure(const PlannerCandidate& c) {
    if (auto it = done.find(c.name); it != done.end()) {
      PlannerMeasure& known = r->tried[it->second];
      if (known.rendered) return known;
    }
    PlannerMeasure m;
    m.candidate = c;
    const Rendered got = RenderOnSample(scene, job, baseline, c, r->sample, cache);
    m.rendered = true;
    const double n = double(r->sample.size());
    double edges = 0, traced = 0, hits = 0, count = 0;  // weighted by what each stands for
    double seconds = 0;
    for (size_t i = 0; i < got.work.size(); ++i) {
      const HogelCounters& w = got.work[i];
      const double stands_for = r->sample[i].weight_count;
      edges += stands_for * double(w.edge_pixels);
      traced += stands_for * double(w.trace.traced);
      hits += stands_for * double(w.trace.hits);
      count += stands_for;
      seconds += w.trace_seconds + w.resample_seconds;
      r->prepass_lines += w.trace.traced + w.trace.culled + w.edge_pixels;
    }
    const double per = count > 0 ? 1 / count : 0;
    m.edge_lines_per_hogel = edges * per;
    const LineCounts lines{traced * per, hits * per, got.lines_per_hogel};
    m.measured_s_per_hogel = seconds / n;
    Score(got, baseline, *r, &m);
    Predict(job, *r, scene, lines, &m);
    return Record(m);
  }
  // A candidate priced but not rendered (its prediction alone rules it out).
  void Priced(const PlannerCandidate& c) {
    if (done.count(c.name)) return;
    PlannerMeasure m;
    m.candidate = c;
    Predict(job, *r, scene, {}, &m);
    Record(m);
  }
  const PlannerMeasure& Record(const PlannerMeasure& m) {
    if (auto it = done.find(m.candidate.name); it != done.end()) {
      r->tried[it->second] = m;
      return r->tried[it->second];
    }
    done[m.candidate.name] = r->tried.size();
    r->tried.push_back(m);
    return r->tried.back();
  }
  // The least predicted cost of a feasible candidate so far (infinite when none).
  double Best() const {
    double best = std::numeric_limits<double>::infinity();
    for (const PlannerMeasure& m : r->tried)
      if (m.rendered && m.feasible) best = std::min(best, m.predicted_s);
    return best;
  }
  // Bisection for the family's coarsest feasible rung, among the rungs that could still win.
  void Family(const std::vector<PlannerCandidate>& ladder) {
    size_t limit = 0;
    const double best = Best();
    for (const PlannerCandidate& c : ladder) {
      PlannerMeasure priced;
      priced.candidate = c;
      Predict(job, *r, scene, {}, &priced);
      if (priced.predicted_s > best * (1 + kPlannerTie)) break;
      ++limit;
    }
    for (size_t i = limit; i < ladder.size(); ++i) Priced(ladder[i]);
    size_t lo = 0, hi = limit;
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (Measure(ladder[mid]).feasible)
        hi = mid;
      else
        lo = mid + 1;
    }
  }
};

// The choice among the rendered, feasible candidates: the least predicted cost; within the tie
// band unsimplified, then the fewest samples, then the earliest family and rung. -1 when none is
// feasible.
int Choose(const std::vector<PlannerMeasure>& tried) {
  double best = std::numeric_limits<double>::infinity();
  for (const PlannerMeasure& m : tried)
    if (m.rendered && m.feasible) best = std::min(best, m.predicted_s);
  int chosen = -1;
  const auto key = [](const PlannerMeasure& x) {
    return std::make_tuple(x.candidate.simplify, x.predicted_samples, int(x.candidate.family),
                           x.candidate.rung);
  };
  for (size_t i = 0; i < tried.size(); ++i) {
    const PlannerMeasure& m = tried[i];
    if (!m.rendered || !m.feasible || m.predicted_s > best * (1 + kPlannerTie)) continue;
    if (chosen < 0 || key(m) < key(tried[size_t(chosen)])) chosen = int(i);
  }
  return chosen;
}

// PlannedSimplify: the chosen candidate on the simplified scene, when the job leaves simplify to
// the planner, a mesh is large enough to simplify and the most it could save (every hit's share
// of the triangles) exceeds what simplifying costs.
void ConsiderSimplify(Search& search) {
  PlannerResult& r = *search.r;
  PlannedSimplify& s = r.simplify;
  const Job& job = search.job;
  if (!PlannerDecidesSimplify(job)) {
    s.why = "the job sets simplify";
    return;
  }
  const std::vector<Mesh>& meshes = search.scene.Desc().meshes;
  if (std::none_of(meshes.begin(), meshes.end(), LargeEnoughToSimplify)) {
    s.why = Printf("no mesh has %lld triangles", (long long)kMinTrianglesToSimplify);
    return;
  }
  const PlannerMeasure chosen = r.tried[size_t(r.chosen)];
  const double hogels = double(job.hogels_x) * job.hogels_y;
  const double most = hogels * chosen.hit_lines_per_hogel * double(r.triangles) / 1e6 *
                      r.coefficients.hit_mtriangle_s;
  const double cost = double(r.triangles) * r.coefficients.simplify_triangle_s;
  if (most <= cost * (1 + kPlannerTie)) {
    s.why = Printf("not tried: it could save at most %.3g thread s, simplifying costs %.3g", most,
                   cost);
    return;
  }
  SceneDesc desc = search.scene.Desc();
  Job simplifying = job;
  simplifying.scene.simplify = SimplifyMode::kAuto;
  SimplifyScene(simplifying, &desc);
  s.tried = true;
  s.summary = desc.simplify;
  s.triangles_after = TriangleCount(desc);
  auto simplified = std::make_shared<const RayScene>(std::move(desc));
  PlannerCandidate c = chosen.candidate;
  c.simplify = true;
  c.name += "+simplify";
  Search again{*simplified, job, search.baseline, search.cache, &r, {}};
  const PlannerMeasure& m = again.Measure(c);
  // None feasible (the choice was the densest, over the target): it stays.
  if (const int best = Choose(r.tried); best >= 0) r.chosen = best;
  s.chosen = r.tried[size_t(r.chosen)].candidate.simplify;
  if (s.chosen) r.simplified_scene = std::move(simplified);
  s.why = Printf("%s; the choice on it %.3f dB over the floor (%s the target), predicted %.3g "
                 "thread s with simplification against %.3g: %s",
                 FormatSimplify(s.summary, s.triangles_after).c_str(), m.cost_db,
                 m.feasible ? "within" : "not within", m.predicted_s, chosen.predicted_s,
                 s.chosen ? "simplified" : "kept as it is");
}

}  // namespace

PlannerResult PlanMethod(const RayScene& scene, const Job& job, TableCache* cache) {
  Stopwatch wall;
  PlannerResult r;
  r.target_db = job.method.planner.within_floor_db;
  r.triangles = scene.Triangles();
  const Window printer = PrinterWindow(job.printer);
  const ViewerModel model = PlannerModel(job);
  r.eyes = int(model.pupils.size());
  r.view_pixels = model.k;
  const int levels = FileLevels(job);
  PickSample(scene, model, levels, &r);
  const Baseline baseline = MeasureBaseline(scene, model, levels, &r);
  MethodOptions defaults = job.method;
  defaults.planner = PlannerOptions{};
  Search search{scene, job, baseline, cache, &r, {}};
  for (PlannerFamily f : kSearchOrder) {
    search.Family(Ladder(f, defaults, printer));
  }
  r.chosen = Choose(r.tried);
  if (r.chosen < 0) {  // nothing coarser is within the target: direct, supersampled if need be
    const std::vector<PlannerCandidate> direct = Ladder(PlannerFamily::kDirect, defaults, printer);
    search.Family(direct);
    r.chosen = Choose(r.tried);
    // Still none: the densest there is.
    if (r.chosen < 0) r.chosen = int(search.done.at(search.Measure(direct.back()).candidate.name));
  }
  ConsiderSimplify(search);
  r.method = r.tried[size_t(r.chosen)].candidate.method;
  r.prepass_s = wall.Seconds();
  return r;
}

std::vector<PlannerMeasure> MeasureOnEveryHogel(const RayScene& scene, const Job& job,
                                                const std::vector<PlannerCandidate>& candidates,
                                                const PlannerResult& fractions) {
  PlannerResult r;
  r.traced_fraction = fractions.traced_fraction;
  r.hit_fraction = fractions.hit_fraction;
  r.triangles = fractions.triangles;
  r.target_db = job.method.planner.within_floor_db;
  const ViewerModel model = PlannerModel(job);
  const std::vector<double> ones(model.pupils.size(), 1.0);
  for (int row = 0; row < job.hogels_y; ++row)
    for (int col = 0; col < job.hogels_x; ++col) {
      r.sample.push_back({{col, row}, SampleStratum::kEvery, ones, ones, 1.0});
    }
  const Baseline baseline = MeasureBaseline(scene, model, FileLevels(job), &r);
  Search search{scene, job, baseline, nullptr, &r, {}};
  std::vector<PlannerMeasure> out;
  for (const PlannerCandidate& c : candidates) {
    if (c.simplify && !fractions.simplified_scene)
      throw std::logic_error("a simplified candidate needs the planner's simplified scene");
    if (!c.simplify) {
      out.push_back(search.Measure(c));
      continue;
    }
    Search simplified{*fractions.simplified_scene, job, baseline, nullptr, &r, {}};
    out.push_back(simplified.Measure(c));
  }
  return out;
}

namespace {

// Adds `count` to the work of coefficient k.
void AddWork(double PlannerCoefficients::*k, double count, PlannerWork* work) {
  for (size_t i = 0; i < kPlannerCoefficientCount; ++i)
    if (kPlannerCoefficients[i].value == k) (*work)[i] += count;
}

}  // namespace

PlannerWork HogelWork(const PlannerMeasure& m, const Job& job) {
  PlannerWork work{};
  auto add = [&](double PlannerCoefficients::*k, double count) { AddWork(k, count, &work); };
  const PlannerFamily f = m.candidate.family;
  const bool dpp = m.candidate.method.name == MethodKind::kDpp;
  add(dpp ? &PlannerCoefficients::hit_dpp_s : &PlannerCoefficients::hit_2pp_s,
      m.hit_lines_per_hogel);
  add(&PlannerCoefficients::hit_mtriangle_s, m.hit_lines_per_hogel * double(m.triangles) / 1e6);
  add(&PlannerCoefficients::miss_s, m.traced_lines_per_hogel - m.hit_lines_per_hogel);
  if (f == PlannerFamily::kDppAdaptive) {
    add(&PlannerCoefficients::adaptive_line_s, m.traced_lines_per_hogel);
    add(&PlannerCoefficients::sample_fill_s, double(m.lines_per_hogel));
  }
  add(&PlannerCoefficients::edge_line_s, m.edge_lines_per_hogel);
  const Window printer = PrinterWindow(job.printer);
  if (double PlannerCoefficients::*pixel = PixelCoefficient(f))
    add(pixel, double(printer.width) * printer.height);
  return work;
}

PlannerWork RunWork(const PlannerMeasure& m, const Job& job, int64_t triangles) {
  PlannerWork work{};
  const Window printer = PrinterWindow(job.printer);
  if (m.candidate.method.name == MethodKind::kDpp)
    AddWork(&PlannerCoefficients::table_pixel_s, double(printer.width) * printer.height, &work);
  if (m.candidate.simplify)
    AddWork(&PlannerCoefficients::simplify_triangle_s, double(triangles), &work);
  return work;
}

double PlannerSeconds(const PlannerWork& work, const PlannerCoefficients& k) {
  double seconds = 0;
  for (size_t i = 0; i < kPlannerCoefficientCount; ++i)
    seconds += work[i] * (k.*kPlannerCoefficients[i].value);
  return seconds;
}

std::vector<PlannerCandidate> PlannerCandidates(const Job& job) {
  MethodOptions defaults = job.method;
  defaults.planner = PlannerOptions{};
  std::vector<PlannerCandidate> out;
  for (PlannerFamily f : kSearchOrder) {
    for (const PlannerCandidate& c : Ladder(f, defaults, PrinterWindow(job.printer)))
      out.push_back(c);
  }
  return out;
}

std::optional<PlannerResult> ResolvePlannedMethod(const RayScene& scene, Job* job,
                                                  TableCache* cache) {
  if (!job->method.planner.enabled) return std::nullopt;
  PlannerResult r = PlanMethod(scene, *job, cache);
  job->method = r.method;
  if (r.simplify.chosen) job->scene.simplify = SimplifyMode::kAuto;
  return r;
}

std::vector<std::string> PlannerResult::Explain() const {
  std::vector<std::string> out;
  int detail = 0;
  for (const SampledHogel& s : sample) detail += s.why == SampleStratum::kDetail;
  out.push_back("sample: " + std::to_string(sample.size()) + " hogels (" + std::to_string(detail) +
                " of most detail, " + std::to_string(int(sample.size()) - detail) +
                " spread over the rest); floor supersampled " + std::to_string(floor_supersample) +
                " x " + std::to_string(floor_supersample) +
                (floor_converged ? "" : " (not converged)") + "; " + std::to_string(eyes) +
                " eyes, " + std::to_string(view_pixels) + " x " + std::to_string(view_pixels) +
                " view pixels a hogel");
  int priced = 0;
  for (size_t i = 0; i < tried.size(); ++i) {
    const PlannerMeasure& m = tried[i];
    if (!m.rendered) {
      ++priced;
      continue;
    }
    out.push_back(Printf(
        "%s%s: %.3f dB over the floor [eyes %.3f..%.3f, hogels %.3f..%.3f], %s %.3g dB (%.2g of "
        "the target); %.4g M samples, predicted %.3g thread s (measured %.3g ms a hogel here)",
        int(i) == chosen ? "* " : "  ", m.candidate.name.c_str(), m.cost_db, m.eye_min_db,
        m.eye_max_db, m.hogel_min_db, m.hogel_max_db, m.feasible ? "within" : "over",
        kPlannerSafety * target_db, kPlannerSafety, m.predicted_samples / 1e6, m.predicted_s,
        m.measured_s_per_hogel * 1e3));
  }
  if (priced > 0) {
    out.push_back("  " + std::to_string(priced) +
                  " more not rendered: each one's predicted cost exceeds a feasible candidate's");
  }
  std::string model = "cost model (thread s):";
  for (const PlannerCoefficient& c : kPlannerCoefficients)
    model +=
        Printf("%s %.3g %s", &c == kPlannerCoefficients ? "" : ",", coefficients.*c.value, c.words);
  out.push_back(model);
  out.push_back("simplify: " + simplify.why);
  out.push_back(Printf("chose %s (pre-pass %.2f s, %.3g M lines)",
                       tried[size_t(chosen)].candidate.name.c_str(), prepass_s,
                       double(prepass_lines) / 1e6));
  return out;
}

nlohmann::json PlannerResult::ToJson() const {
  nlohmann::json j;
  j["target_db"] = target_db;
  j["floor_supersample"] = floor_supersample;
  j["floor_converged"] = floor_converged;
  j["prepass_s"] = prepass_s;
  j["prepass_lines"] = prepass_lines;
  j["traced_fraction"] = traced_fraction;
  j["hit_fraction"] = hit_fraction;
  j["sample"] = nlohmann::json::array();
  for (const SampledHogel& s : sample)
    j["sample"].push_back({{"col", s.hogel.col}, {"row", s.hogel.row}, {"why", NameOf(s.why)}});
  j["candidates"] = nlohmann::json::array();
  for (const PlannerMeasure& m : tried) {
    nlohmann::json c{{"name", m.candidate.name},
                     {"family", NameOf(m.candidate.family)},
                     {"rendered", m.rendered},
                     {"predicted_s", m.predicted_s},
                     {"predicted_samples", m.predicted_samples},
                     {"lines_per_hogel", m.lines_per_hogel},
                     {"traced_lines_per_hogel", m.traced_lines_per_hogel},
                     {"hit_lines_per_hogel", m.hit_lines_per_hogel},
                     {"triangles", m.triangles}};
    if (m.rendered) {
      c["cost_db"] = m.cost_db;
      c["eye_min_db"] = m.eye_min_db;
      c["eye_max_db"] = m.eye_max_db;
      c["hogel_min_db"] = m.hogel_min_db;
      c["hogel_max_db"] = m.hogel_max_db;
      c["feasible"] = m.feasible;
      c["edge_lines_per_hogel"] = m.edge_lines_per_hogel;
      c["measured_s_per_hogel"] = m.measured_s_per_hogel;
    }
    j["candidates"].push_back(c);
  }
  j["chosen"] = tried[size_t(chosen)].candidate.name;
  j["simplify"] = {{"tried", simplify.tried}, {"chosen", simplify.chosen}, {"why", simplify.why}};
  if (simplify.tried) {
    j["simplify"]["triangles_before"] = simplify.summary.triangles_before;
    j["simplify"]["triangles_after"] = simplify.triangles_after;
  }
  j["coefficients"] = nlohmann::json::object();
  for (const PlannerCoefficient& c : kPlannerCoefficients)
    j["coefficients"][c.key] = coefficients.*c.value;
  return j;
}

}  // namespace hogel
