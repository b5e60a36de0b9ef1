#include "preview/views.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <glm/geometric.hpp>

#include "common/parallel.h"
#include "formats/encode.h"
#include "pipeline/window_tracer.h"

namespace hogel {
namespace {

// Where direction d falls in the window, in pixel coordinates; false outside the window.
bool WindowPixel(const Window& w, const glm::dvec3& d, glm::dvec2* px) {
  if (!(d.z > 0)) return false;
  *px = w.TanToPixel(Window::ToTan(d));
  return px->x >= -0.5 && px->x <= w.width - 0.5 && px->y >= -0.5 && px->y <= w.height - 0.5;
}

// The four pixels bilinear interpolation at `px` reads, and their weights (edges clamped).
struct BilinearTaps {
  int x0, y0, x1, y1;
  float fx, fy;
};
BilinearTaps Taps(int width, int height, glm::dvec2 px) {
  const double x = std::clamp(px.x, 0.0, double(width - 1));
  const double y = std::clamp(px.y, 0.0, double(height - 1));
  BilinearTaps t;
  t.x0 = std::min(int(x), width - 2 < 0 ? 0 : width - 2);
  t.y0 = std::min(int(y), height - 2 < 0 ? 0 : height - 2);
  t.x1 = std::min(t.x0 + 1, width - 1);
  t.y1 = std::min(t.y0 + 1, height - 1);
  t.fx = float(x - t.x0);
  t.fy = float(y - t.y0);
  return t;
}

// Bilinear interpolation of pixel(x, y, out) (writes 3 floats) at `px`; adds the result to sum.
template <typename Pixel>
void AddBilinear(const BilinearTaps& t, Pixel pixel, float* sum) {
  float a[3], b[3], c[3], d[3];
  pixel(t.x0, t.y0, a);
  pixel(t.x1, t.y0, b);
  pixel(t.x0, t.y1, c);
  pixel(t.x1, t.y1, d);
  for (int k = 0; k < 3; ++k) {
    sum[k] +=
        (1 - t.fy) * ((1 - t.fx) * a[k] + t.fx * b[k]) + t.fy * ((1 - t.fx) * c[k] + t.fx * d[k]);
  }
}

// Calls see(eye, u, v, window pixel) for every line of hogel (col, row) a view sees inside the
// printer window: every eye, view pixel (u, v) of the hogel, and pupil point, in that order.
template <typename See>
void ForEachLineOfHogel(const HogelGrid& g, const Window& w, int col, int row, int k,
                        const std::vector<std::vector<glm::dvec3>>& pupils, See see) {
  for (size_t e = 0; e < pupils.size(); ++e)
    for (int v = row * k; v < (row + 1) * k; ++v)
      for (int u = col * k; u < (col + 1) * k; ++u) {
        const glm::dvec3 x = ViewPoint(g, u, v, k);
        for (const glm::dvec3& q : pupils[e]) {
          glm::dvec2 px;
          if (WindowPixel(w, glm::normalize(q - x), &px)) see(e, u, v, px);
        }
      }
}

// The views add each pupil point's value to their pixels; this divides hogel (col, row)'s pixels by
// the number of pupil points.
void MeanOverPupil(const std::vector<std::vector<glm::dvec3>>& pupils, int col, int row, int k,
                   std::vector<ImageF>* views) {
  for (size_t e = 0; e < pupils.size(); ++e) {
    const float n = float(pupils[e].size());
    for (int v = row * k; v < (row + 1) * k; ++v)
      for (int u = col * k; u < (col + 1) * k; ++u) {
        float* out = (*views)[e].Pixel(u, v);
        for (int c = 0; c < 3; ++c) out[c] /= n;
      }
  }
}

std::vector<std::vector<glm::dvec3>> Pupils(const std::vector<glm::dvec3>& eyes,
                                            const ViewOptions& o) {
  std::vector<std::vector<glm::dvec3>> pupils;
  for (const glm::dvec3& e : eyes) pupils.push_back(PupilPoints(e, o));
  return pupils;
}

// Fills hogel (col, row)'s pixels of every view from its printed image, pixel(x, y, out) writing
// the 3 floats of pixel (x, y) of the W x H window: the mean over the pupil of the bilinear reads
// of every line.
template <typename Pixel>
void ViewHogel(const HogelGrid& g, const Window& w, int col, int row, int k,
               const std::vector<std::vector<glm::dvec3>>& pupils, Pixel pixel,
               std::vector<ImageF>* views) {
  ForEachLineOfHogel(g, w, col, row, k, pupils, [&](size_t e, int u, int v, glm::dvec2 px) {
    float value[3] = {0, 0, 0};
    AddBilinear(Taps(w.width, w.height, px), pixel, value);
    float* out = (*views)[e].Pixel(u, v);
    for (int c = 0; c < 3; ++c) out[c] += value[c];
  });
  MeanOverPupil(pupils, col, row, k, views);
}

int Subsamples(const ViewOptions& o) {
  return std::clamp(o.subsamples, 1, kMaxSubsamples);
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

glm::dvec3 ViewPoint(const HogelGrid& g, int u, int v, int k) {
  return {((u + 0.5) / k - g.nx / 2.0) * g.pitch_mm, (g.ny / 2.0 - (v + 0.5) / k) * g.pitch_mm,
          0.0};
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
  const HogelGrid& g = h.Grid();
  const int k = Subsamples(o);
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx * k, g.ny * k, 3));
  const std::vector<std::vector<glm::dvec3>> pupils = Pupils(eyes, o);
  const Window& w = h.CanonicalWindow();
  const int f = std::max(1, o.pyramid_factor);
  // The level covers the same window with f x f fewer pixels.
  const Window level{w.tan_half_x, w.tan_half_y, w.width / f, w.height / f};
  std::mutex fallback_mutex;
  ParallelFor(size_t(g.nx) * g.ny, 1, [&](size_t begin, size_t end, int) {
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
      ViewHogel(g, reduced ? level : w, col, row, k, pupils, pixel, &views);
      if (progress) progress->Advance();
    }
  });
  return views;
}

std::vector<ImageF> GroundTruthViews(const RayScene& scene, const HogelGrid& g, const Window& w,
                                     const std::vector<glm::dvec3>& eyes, const ViewOptions& o) {
  const int k = Subsamples(o);
  const int width = g.nx * k, height = g.ny * k;
  std::vector<ImageF> views(eyes.size(), ImageF(width, height, 3));
  const std::vector<std::vector<glm::dvec3>> pupils = Pupils(eyes, o);
  ParallelFor(eyes.size() * size_t(height), 1, [&](size_t begin, size_t end, int) {
    TraceCounters counters;
    for (size_t i = begin; i < end; ++i) {
      const size_t e = i / height;
      const int v = int(i % height);
      const float weight = 1.0f / float(pupils[e].size());
      for (const glm::dvec3& q : pupils[e]) {
        glm::dvec3 points[16], dirs[16];
        float* outs[16];
        for (int u0 = 0; u0 < width; u0 += 16) {
          int lanes = 0;
          for (int u = u0; u < std::min(width, u0 + 16); ++u) {
            const glm::dvec3 x = ViewPoint(g, u, v, k);
            const glm::dvec3 d = glm::normalize(q - x);
            glm::dvec2 px;
            if (!WindowPixel(w, d, &px)) continue;  // the printer cannot emit it: dark
            points[lanes] = x;
            dirs[lanes] = d;
            outs[lanes++] = views[e].Pixel(u, v);
          }
          if (lanes > 0) TraceLines(scene, points, dirs, lanes, weight, outs, &counters);
        }
      }
    }
  });
  return views;
}

std::vector<ImageF> PrinterFloorViews(const RayScene& scene, const HogelGrid& g, const Window& w,
                                      const std::vector<glm::dvec3>& eyes, const ViewOptions& o,
                                      int supersample, int levels, int64_t* lines) {
  const int k = Subsamples(o), n = std::max(1, supersample);
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx * k, g.ny * k, 3));
  const std::vector<std::vector<glm::dvec3>> pupils = Pupils(eyes, o);
  std::atomic<int64_t> traced{0};
  ParallelFor(size_t(g.nx) * g.ny, 1, [&](size_t begin, size_t end, int) {
    TraceCounters counters;
    std::vector<int64_t> needed;  // printed pixels y * W + x the views read
    std::vector<float> printed;   // their ideal values, 3 per entry of `needed`
    for (size_t i = begin; i < end; ++i) {
      const int col = int(i % g.nx), row = int(i / g.nx);
      needed.clear();
      ForEachLineOfHogel(g, w, col, row, k, pupils, [&](size_t, int, int, glm::dvec2 px) {
        const BilinearTaps t = Taps(w.width, w.height, px);
        for (int y : {t.y0, t.y1})
          for (int x : {t.x0, t.x1}) needed.push_back(int64_t(y) * w.width + x);
      });
      std::sort(needed.begin(), needed.end());
      needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
      printed.assign(needed.size() * 3, 0.0f);
      // Each pixel's pencil, sub-sample by sub-sample, 16 pixels per packet.
      const glm::dvec3 p = g.Center(col, row);
      const float weight = 1.0f / float(n * n);
      for (size_t j0 = 0; j0 < needed.size(); j0 += 16) {
        const int lanes = int(std::min<size_t>(16, needed.size() - j0));
        float* outs[16];
        for (int l = 0; l < lanes; ++l) outs[l] = &printed[(j0 + l) * 3];
        for (int sy = 0; sy < n; ++sy)
          for (int sx = 0; sx < n; ++sx) {
            glm::dvec3 dirs[16];
            for (int l = 0; l < lanes; ++l) {
              const int64_t at = needed[j0 + l];
              dirs[l] = PencilDirection(w, int(at % w.width), int(at / w.width), sx, sy, n);
            }
            TracePacket(scene, p, dirs, lanes, weight, outs, &counters);
          }
      }
      if (levels > 0) {  // as the files store them: sRGB codes, decoded back to linear
        for (float& v : printed) {
          v = SrgbToLinear(std::round(LinearToSrgb(std::clamp(v, 0.0f, 1.0f)) * float(levels)) /
                           float(levels));
        }
      }
      auto pixel = [&](int x, int y, float* out) {
        const int64_t at = int64_t(y) * w.width + x;
        const size_t slot =
            size_t(std::lower_bound(needed.begin(), needed.end(), at) - needed.begin());
        std::copy_n(&printed[slot * 3], 3, out);
      };
      ViewHogel(g, w, col, row, k, pupils, pixel, &views);
    }
    traced += counters.traced + counters.culled;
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
  floor.views = PrinterFloorViews(scene, g, w, eyes, o, 1, levels);
  double psnr = mean_psnr(floor.views);
  for (int s = 2; s <= kMaxFloorSupersample; s *= 2) {
    std::vector<ImageF> finer = PrinterFloorViews(scene, g, w, eyes, o, s, levels);
    const double finer_psnr = mean_psnr(finer);
    floor.views = std::move(finer);
    floor.supersample = s;
    floor.change_db = std::abs(finer_psnr - psnr);
    psnr = finer_psnr;
    if (floor.change_db < 0.1) {
      floor.converged = true;
      break;
    }
  }
  return floor;
}

double SrgbPsnr(const ImageF& a, const ImageF& b) {
  double se = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    double d = double(LinearToSrgb(a.pixels[i])) - LinearToSrgb(b.pixels[i]);
    se += d * d;
  }
  return se > 0 ? std::min(99.0, 10 * std::log10(double(a.pixels.size()) / se)) : 99.0;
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
