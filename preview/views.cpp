#include "preview/views.h"

#include <algorithm>
#include <cmath>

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

void Bilinear(const ImageF& img, glm::dvec2 px, float* out) {
  const double x = std::clamp(px.x, 0.0, double(img.width - 1));
  const double y = std::clamp(px.y, 0.0, double(img.height - 1));
  const int x0 = std::min(int(x), img.width - 2 < 0 ? 0 : img.width - 2);
  const int y0 = std::min(int(y), img.height - 2 < 0 ? 0 : img.height - 2);
  const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const float fx = float(x - x0), fy = float(y - y0);
  for (int k = 0; k < 3; ++k) {
    out[k] = (1 - fy) * ((1 - fx) * img.Pixel(x0, y0)[k] + fx * img.Pixel(x1, y0)[k]) +
             fy * ((1 - fx) * img.Pixel(x0, y1)[k] + fx * img.Pixel(x1, y1)[k]);
  }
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

std::vector<ImageF> SynthesizeViews(const PrintedHologram& h, const std::vector<glm::dvec3>& eyes,
                                    const ViewOptions& o, Progress* progress) {
  const HogelGrid& g = h.Grid();
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx, g.ny, 3));
  std::vector<std::vector<glm::dvec3>> pupils;
  for (const glm::dvec3& e : eyes) pupils.push_back(PupilPoints(e, o));
  ParallelFor(size_t(g.nx) * g.ny, 1, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i) {
      const HogelIndex hi{int(i % g.nx), int(i / g.nx)};
      const ImageF image = h.DecodeHogel(hi);
      const glm::dvec3 p = g.Center(hi.col, hi.row);
      for (size_t e = 0; e < eyes.size(); ++e) {
        float sum[3] = {0, 0, 0};
        for (const glm::dvec3& q : pupils[e]) {
          glm::dvec2 px;
          if (!WindowPixel(h.CanonicalWindow(), glm::normalize(q - p), &px)) continue;
          float v[3];
          Bilinear(image, px, v);
          for (int k = 0; k < 3; ++k) sum[k] += v[k];
        }
        float* out = views[e].Pixel(hi.col, hi.row);
        for (int k = 0; k < 3; ++k) out[k] = sum[k] / float(pupils[e].size());
      }
      if (progress) progress->Advance();
    }
  });
  return views;
}

std::vector<ImageF> GroundTruthViews(const RayScene& scene, const HogelGrid& g, const Window& w,
                                     const std::vector<glm::dvec3>& eyes, const ViewOptions& o) {
  std::vector<ImageF> views(eyes.size(), ImageF(g.nx, g.ny, 3));
  ParallelFor(eyes.size() * size_t(g.ny), 1, [&](size_t begin, size_t end, int) {
    TraceCounters counters;
    for (size_t i = begin; i < end; ++i) {
      const size_t e = i / g.ny;
      const int row = int(i % g.ny);
      const std::vector<glm::dvec3> pupil = PupilPoints(eyes[e], o);
      const float weight = 1.0f / float(pupil.size());
      for (const glm::dvec3& q : pupil) {
        glm::dvec3 points[16], dirs[16];
        float* outs[16];
        for (int c0 = 0; c0 < g.nx; c0 += 16) {
          int lanes = 0;
          for (int c = c0; c < std::min(g.nx, c0 + 16); ++c) {
            const glm::dvec3 p = g.Center(c, row);
            const glm::dvec3 d = glm::normalize(q - p);
            glm::dvec2 px;
            if (!WindowPixel(w, d, &px)) continue;  // the printer cannot emit it: dark
            points[lanes] = p;
            dirs[lanes] = d;
            outs[lanes++] = views[e].Pixel(c, row);
          }
          if (lanes > 0) TraceLines(scene, points, dirs, lanes, weight, outs, &counters);
        }
      }
    }
  });
  return views;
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
    m.max_abs = std::max(m.max_abs, std::abs(double(LinearToSrgb(a.pixels[i])) - LinearToSrgb(b.pixels[i])));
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
