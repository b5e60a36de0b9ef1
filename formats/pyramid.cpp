#include "formats/pyramid.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace hogel {

std::vector<int> PyramidFactors(int width, int height) {
  std::vector<int> out;
  for (int f : kPyramidFactors) {
    if (width % f == 0 && height % f == 0) out.push_back(f);
  }
  return out;
}

namespace {

// Box means of n x n blocks of an RGB band (of the printable range: each value clamped to [0, 1]
// first, as the 8-bit files clip it) into `out`'s rows from `out_y0`, the block's pixels summed a
// row at a time. F > 0 fixes n at compile time, so that the inner sums unroll and vectorise;
// F = 0 takes n from `runtime_n`.
template <int F>
void ReduceRgb(const ImageF& in, int out_y0, ImageF* out, int runtime_n) {
  const int n = F > 0 ? F : runtime_n;
  const int w = in.width / n, h = in.height / n;
  const float scale = 1.0f / float(n * n);
  for (int y = 0; y < h; ++y) {
    float* o = out->Pixel(0, out_y0 + y);
    std::fill(o, o + size_t(w) * 3, 0.0f);
    for (int dy = 0; dy < n; ++dy) {
      const float* p = in.Pixel(0, y * n + dy);
      for (int x = 0; x < w; ++x, p += 3 * n) {
        float r = 0, g = 0, b = 0;
        for (int dx = 0; dx < n; ++dx) {
          r += std::clamp(p[3 * dx], 0.0f, 1.0f);
          g += std::clamp(p[3 * dx + 1], 0.0f, 1.0f);
          b += std::clamp(p[3 * dx + 2], 0.0f, 1.0f);
        }
        o[3 * x] += r;
        o[3 * x + 1] += g;
        o[3 * x + 2] += b;
      }
    }
    for (size_t i = 0; i < size_t(w) * 3; ++i) o[i] *= scale;
  }
}

}  // namespace

void ReduceImage(const ImageF& in, int f, ImageF* out) {
  if (f < 1 || in.width % f != 0 || in.height % f != 0 || in.channels != 3) {
    throw std::logic_error("ReduceImage: an RGB image and a factor that divides it are needed");
  }
  out->Reshape(in.width / f, in.height / f, 3);
  ReduceRows(in, 0, f, out);
}

void ReduceRows(const ImageF& band, int band_y0, int f, ImageF* out) {
  if (f < 1 || band.channels != 3 || band.width % f != 0 || band.height % f != 0 ||
      band_y0 % f != 0 || out->width != band.width / f || out->channels != 3 ||
      (band_y0 + band.height) / f > out->height) {
    throw std::logic_error("ReduceRows: an RGB band of whole f x f blocks inside `out` is needed");
  }
  switch (f) {
    case 2:
      return ReduceRgb<2>(band, band_y0 / f, out, f);
    case 4:
      return ReduceRgb<4>(band, band_y0 / f, out, f);
    default:
      return ReduceRgb<0>(band, band_y0 / f, out, f);
  }
}

}  // namespace hogel
