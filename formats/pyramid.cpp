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

std::string PyramidPath(int factor, HogelIndex h) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/%d/%04d/%04d.tif", kPyramidDir, factor, h.row, h.col);
  return buf;
}

namespace {

// Box means of F x F blocks of an RGB image (of the printable range: each value clamped to [0, 1]
// first, as the 8-bit files clip it), the block's pixels summed a row at a time (F known
// at compile time so the inner sums unroll and vectorise).
template <int F>
void ReduceRgb(const ImageF& in, ImageF* out) {
  const int w = in.width / F, h = in.height / F;
  const float scale = 1.0f / float(F * F);
  for (int y = 0; y < h; ++y) {
    float* o = out->Pixel(0, y);
    std::fill(o, o + size_t(w) * 3, 0.0f);
    for (int dy = 0; dy < F; ++dy) {
      const float* p = in.Pixel(0, y * F + dy);
      for (int x = 0; x < w; ++x, p += 3 * F) {
        float r = 0, g = 0, b = 0;
        for (int dx = 0; dx < F; ++dx) {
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
  switch (f) {
    case 2: return ReduceRgb<2>(in, out);
    case 4: return ReduceRgb<4>(in, out);
    default: break;
  }
  const int w = in.width / f, h = in.height / f;
  const float scale = 1.0f / float(f * f);
  for (int y = 0; y < h; ++y) {
    float* o = out->Pixel(0, y);
    std::fill(o, o + size_t(w) * 3, 0.0f);
    for (int dy = 0; dy < f; ++dy) {
      const float* p = in.Pixel(0, y * f + dy);
      for (int x = 0; x < w; ++x)
        for (int dx = 0; dx < f; ++dx, p += 3)
          for (int c = 0; c < 3; ++c) o[3 * x + c] += std::clamp(p[c], 0.0f, 1.0f);
    }
    for (size_t i = 0; i < size_t(w) * 3; ++i) o[i] *= scale;
  }
}

}  // namespace hogel
