#include "preview/views.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "common/parallel.h"
#include "common/srgb.h"

namespace hogel {
namespace {

std::vector<std::vector<glm::dvec3>> Pupils(const std::vector<glm::dvec3>& eyes,
                                            const ViewOptions& o) {
  std::vector<std::vector<glm::dvec3>> pupils;
  for (const glm::dvec3& e : eyes) pupils.push_back(PupilPoints(e, o));
  return pupils;
}

// Copies hogel (col, row)'s block into its pixels of every view.
void PlaceBlock(const ViewerModel& m, int col, int row, const float* block,
                std::vector<ImageF>* views) {
  const int k = m.k;
  for (size_t e = 0; e < views->size(); ++e)
    for (int v = 0; v < k; ++v) {
      const float* from = block + (e * k + size_t(v)) * k * 3;
      std::copy_n(from, size_t(k) * 3, (*views)[e].Pixel(col * k, row * k + v));
    }
}

int Subsamples(const ViewOptions& o) {
  return std::clamp(o.subsamples, 1, kMaxSubsamples);
}

ViewerModel ModelOf(const HogelGrid& g, const Window& w, const std::vector<glm::dvec3>& eyes,
                    const ViewOptions& o) {
  return ViewerModel{g, w, Subsamples(o), Pupils(eyes, o)};
}

float Luma(const float* p) {
  return 0.299f * LinearToSrgb(p[0]) + 0.587f * LinearToSrgb(p[1]) + 0.114f * LinearToSrgb(p[2]);
}

}  // namespace

std::vector<glm::dvec3> PupilPoints(const glm::dvec3& eye, const ViewOptions& o) {
  if (!(o.pupil_mm > 0) || o.pupil_samples <= 1) return {eye};
  std::vector<glm::dvec3> points;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < o.pupil_samples; ++i) {
    double r = 0.5 * o.pupil_mm * std::sqrt((i + 0.5) / o.pupil_samples);
    double a = i * golden;
    points.push_back(eye + glm::dvec3(r * std::cos(a), r * std::sin(a), 0.0));
  }
  return points;
}

int PyramidFactorFor(const PrintedHologram& h, int subsamples, std::string* reason) {
  const Window& w = h.CanonicalWindow();
  const double pixel_rad = 2 * w.tan_half_x / w.width;  // the centre pixel, the largest
  const double view_mm = h.Grid().pitch_mm / std::max(subsamples, kDefaultSubsamples);
  const double depth = h.SceneDepthMm();
  int chosen = 1;
  for (int f : h.PyramidLevels()) {
    if (f * pixel_rad * depth <= view_mm) chosen = f;
  }
  char buf[320];
  if (h.PyramidLevels().empty()) {
    std::snprintf(buf, sizeof buf, "the run wrote no preview pyramid");
  } else {
    std::snprintf(buf, sizeof buf,
                  "%s: a 1/f level blurs by f x %.3g mrad, which at the scene's |z|max %.4g mm "
                  "must stay within pitch / max(K, %d) = %.4g mm",
                  chosen > 1 ? ("pyramid level 1/" + std::to_string(chosen)).c_str()
                             : "the full files (no pyramid level is fine enough)",
                  pixel_rad * 1e3, depth, kDefaultSubsamples, view_mm);
  }
  if (reason) *reason = buf;
  return chosen;
}

std::vector<ImageF> SynthesizeViews(const PrintedHologram& h, const std::vector<glm::dvec3>& eyes,
                                    const ViewOptions& o, Progress* progress,
                                    std::vector<std::string>* fallbacks) {
  const ViewerModel m = ModelOf(h.Grid(), h.CanonicalWindow(), eyes, o);
  const HogelGrid& g = m.grid;
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx * m.k, g.ny * m.k, 3));
  const Window& w = m.window;
  const int f = std::max(1, o.pyramid_factor);
  // The level covers the same window with f x f fewer pixels.
  const Window level{w.tan_half_x, w.tan_half_y, w.width / f, w.height / f};
  std::mutex fallback_mutex;
  ParallelFor(size_t(g.nx) * g.ny, 1, [&](size_t begin, size_t end, int) {
    std::vector<float> block(m.BlockFloats());
    for (size_t i = begin; i < end; ++i) {
      const int col = int(i % g.nx), row = int(i / g.nx);
      if (!h.Has({col, row})) {  // a partial output (--allow-missing): the hogel stays dark
        if (progress) progress->Advance();
        continue;
      }
      // Decoded into buffers the thread keeps, and only the pixels the views read are converted
      // to linear light (a full float image per hogel cost more than decoding its file).
      thread_local DecodedHogel image;
      std::string why;
      const bool reduced = f > 1 && h.DecodePyramidInto({col, row}, f, &image, &why);
      if (f > 1 && !reduced && fallbacks) {
        std::lock_guard<std::mutex> lock(fallback_mutex);
        fallbacks->push_back(why);
      }
      if (!reduced) h.DecodeHogelInto({col, row}, &image);
      auto pixel = [&](int x, int y, float* out) { image.Linear(x, y, out); };
      ViewBlock(m, reduced ? level : w, col, row, pixel, block.data());
      PlaceBlock(m, col, row, block.data(), &views);
      if (progress) progress->Advance();
    }
  });
  return views;
}

std::vector<ImageF> GroundTruthViews(const RayScene& scene, const HogelGrid& g, const Window& w,
                                     const std::vector<glm::dvec3>& eyes, const ViewOptions& o) {
  const ViewerModel m = ModelOf(g, w, eyes, o);
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx * m.k, g.ny * m.k, 3));
  ParallelFor(size_t(g.nx) * g.ny, 1, [&](size_t begin, size_t end, int) {
    std::vector<float> block(m.BlockFloats());
    for (size_t i = begin; i < end; ++i) {
      const int col = int(i % g.nx), row = int(i / g.nx);
      TruthBlock(scene, m, col, row, block.data());
      PlaceBlock(m, col, row, block.data(), &views);
    }
  });
  return views;
}

std::vector<ImageF> PrinterFloorViews(const RayScene& scene, const HogelGrid& g, const Window& w,
                                      const std::vector<glm::dvec3>& eyes, const ViewOptions& o,
                                      int supersample, int levels, int64_t* lines) {
  const ViewerModel m = ModelOf(g, w, eyes, o);
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx * m.k, g.ny * m.k, 3));
  std::atomic<int64_t> traced{0};
  ParallelFor(size_t(g.nx) * g.ny, 1, [&](size_t begin, size_t end, int) {
    std::vector<float> block(m.BlockFloats());
    int64_t count = 0;
    for (size_t i = begin; i < end; ++i) {
      const int col = int(i % g.nx), row = int(i / g.nx);
      FloorBlock(scene, m, col, row, supersample, levels, block.data(), &count);
      PlaceBlock(m, col, row, block.data(), &views);
    }
    traced += count;
  });
  if (lines) *lines = traced;
  return views;
}

PrinterFloor ComputePrinterFloor(const RayScene& scene, const HogelGrid& g, const Window& w,
                                 const std::vector<glm::dvec3>& eyes, const ViewOptions& o,
                                 const std::vector<ImageF>& truths, int levels) {
  auto mean_psnr = [&](const std::vector<ImageF>& views) {
    double sum = 0;
    for (size_t e = 0; e < views.size(); ++e) sum += SrgbPsnr(views[e], truths[e]);
    return views.empty() ? 0.0 : sum / double(views.size());
  };
  PrinterFloor floor;
  static_cast<FloorConvergence&>(floor) = ConvergeFloor([&](int s) {
    floor.views = PrinterFloorViews(scene, g, w, eyes, o, s, levels);
    return mean_psnr(floor.views);
  });
  return floor;
}

double SrgbPsnr(const ImageF& a, const ImageF& b) {
  return PsnrOfSquaredError(SrgbSquaredError(a.pixels.data(), b.pixels.data(), a.pixels.size()),
                            a.pixels.size());
}

ViewMetrics CompareViews(const ImageF& a, const ImageF& b) {
  ViewMetrics m;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    m.max_abs = std::max(m.max_abs,
                         std::abs(double(LinearToSrgb(a.pixels[i])) - LinearToSrgb(b.pixels[i])));
  }
  m.psnr_db = SrgbPsnr(a, b);
  // SSIM of the luma over 7 x 7 windows (the whole image when it is smaller).
  const int wx = std::min(7, a.width), wy = std::min(7, a.height);
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  double total = 0;
  int windows = 0;
  for (int y0 = 0; y0 + wy <= a.height; ++y0)
    for (int x0 = 0; x0 + wx <= a.width; ++x0) {
      double ma = 0, mb = 0, va = 0, vb = 0, cov = 0;
      const int n = wx * wy;
      for (int y = y0; y < y0 + wy; ++y)
        for (int x = x0; x < x0 + wx; ++x) {
          ma += Luma(a.Pixel(x, y));
          mb += Luma(b.Pixel(x, y));
        }
      ma /= n;
      mb /= n;
      for (int y = y0; y < y0 + wy; ++y)
        for (int x = x0; x < x0 + wx; ++x) {
          double da = Luma(a.Pixel(x, y)) - ma, db = Luma(b.Pixel(x, y)) - mb;
          va += da * da;
          vb += db * db;
          cov += da * db;
        }
      va /= n - 1 > 0 ? n - 1 : 1;
      vb /= n - 1 > 0 ? n - 1 : 1;
      cov /= n - 1 > 0 ? n - 1 : 1;
      total += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
      ++windows;
    }
  m.ssim = windows > 0 ? total / windows : 1.0;
  return m;
}

ImageF ErrorMap(const ImageF& a, const ImageF& b, float gain) {
  ImageF out(a.width, a.height, 3);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      float e = 0;
      for (int k = 0; k < 3; ++k) {
        e = std::max(e, std::abs(LinearToSrgb(a.Pixel(x, y)[k]) - LinearToSrgb(b.Pixel(x, y)[k])));
      }
      float v = SrgbToLinear(std::min(1.0f, e * gain));  // stored linear, shown as e * gain
      out.Pixel(x, y)[0] = out.Pixel(x, y)[1] = out.Pixel(x, y)[2] = v;
    }
  return out;
}

}  // namespace hogel
