#include "pipeline/resample.h"

#include "pipeline/ray_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hogel {
namespace {

double Sinc(double x) {
  if (std::abs(x) < 1e-12) return 1.0;
  x *= M_PI;
  return std::sin(x) / x;
}

// Kernel value at x (in source pixels) and its support radius.
double Kernel(Filter f, double x) {
  x = std::abs(x);
  switch (f) {
    case Filter::kBilinear:
    case Filter::kDepth:
      return x < 1 ? 1 - x : 0;  // depth: bilinear between its edges
    case Filter::kCatmullRom:
      if (x < 1) return 1.5 * x * x * x - 2.5 * x * x + 1;
      if (x < 2) return -0.5 * x * x * x + 2.5 * x * x - 4 * x + 2;
      return 0;
    case Filter::kLanczos3:
      return x < 3 ? Sinc(x) * Sinc(x / 3) : 0;
    case Filter::kNearest:
      return 0;  // nearest has its own one-tap table
  }
  return 0;
}

double Support(Filter f) {
  switch (f) {
    case Filter::kBilinear:
    case Filter::kDepth:
      return 1;
    case Filter::kCatmullRom:
      return 2;
    default:
      return 3;
  }
}

}  // namespace

bool OneSurface(const float* z, int n, double span) {
  float lo = z[0], hi = z[0];
  for (int i = 1; i < n; ++i) {
    lo = std::min(lo, z[i]);
    hi = std::max(hi, z[i]);
  }
  if (lo == kBackgroundDepth) return true;   // all background
  if (hi == kBackgroundDepth) return false;  // surface and background
  static const double slope = std::tan(kEdgeSlopeDeg * M_PI / 180);
  // The nearer surface sets the scale (a surface crossing the plate gets the 1 um alone).
  const double reach = lo < 0 && hi > 0 ? 0 : std::min(std::abs(double(lo)), std::abs(double(hi)));
  return double(hi) - double(lo) <= reach * span * slope + 1e-3;
}

Resampler::Axis Resampler::BuildAxis(int src, int dst, Filter filter, int margin) {
  Axis axis;
  const double ratio = double(src - 2 * margin) / dst;
  if (filter == Filter::kNearest) {
    axis.taps = 1;
    for (int i = 0; i < dst; ++i) {
      double s = (i + 0.5) * ratio - 0.5 + margin;
      // Ties (exact half positions) go to the larger index: floor(s + 0.5).
      axis.index.push_back(std::clamp(int(std::floor(s + 0.5)), 0, src - 1));
      axis.weight.push_back(1.0f);
    }
    return axis;
  }
  const double scale = std::max(1.0, ratio);
  const double radius = Support(filter) * scale;
  axis.taps = int(std::ceil(2 * radius)) + 1;
  for (int i = 0; i < dst; ++i) {
    double s = (i + 0.5) * ratio - 0.5 + margin;
    int first = int(std::ceil(s - radius));
    std::vector<double> w(axis.taps, 0.0);
    std::vector<int> idx(axis.taps, 0);
    double sum = 0;
    for (int t = 0; t < axis.taps; ++t) {
      int j = first + t;
      w[t] = Kernel(filter, (j - s) / scale);
      idx[t] = std::clamp(j, 0, src - 1);
      sum += w[t];
    }
    for (int t = 0; t < axis.taps; ++t) {
      axis.index.push_back(idx[t]);
      axis.weight.push_back(float(w[t] / sum));
    }
  }
  return axis;
}

Resampler::Resampler(int src_w, int src_h, int dst_w, int dst_h, Filter filter, int margin)
    : src_w_(src_w), src_h_(src_h), dst_w_(dst_w), dst_h_(dst_h) {
  x_ = BuildAxis(src_w, dst_w, filter, margin);
  y_ = BuildAxis(src_h, dst_h, filter, margin);
}

size_t Resampler::TableBytes() const {
  return (x_.index.size() + y_.index.size()) * (sizeof(int) + sizeof(float));
}

void Resampler::Apply(const ImageF& src, ImageF* dst, std::vector<float>* scratch) const {
  Horizontal(src, scratch);
  dst->Reshape(dst_w_, dst_h_, src.channels);
  Vertical(*scratch, src.channels, 0, dst_h_, dst->pixels.data());
}

void Resampler::Horizontal(const ImageF& src, std::vector<float>* scratch) const {
  const int c = src.channels;
  // src_w x src_h -> dst_w x src_h. Every output value is written once.
  scratch->resize(size_t(dst_w_) * src_h_ * c);
  const int xt = x_.taps;
  for (int y = 0; y < src_h_; ++y) {
    const float* row = src.Pixel(0, y);
    float* out = scratch->data() + size_t(y) * dst_w_ * c;
    for (int x = 0; x < dst_w_; ++x, out += c) {
      const int* idx = &x_.index[size_t(x) * xt];
      const float* w = &x_.weight[size_t(x) * xt];
      if (c == 3) {
        AccumulateRgb(row, idx, w, xt, out);
      } else {
        for (int k = 0; k < c; ++k) {
          float sum = 0;
          for (int t = 0; t < xt; ++t) sum += w[t] * row[size_t(idx[t]) * c + k];
          out[k] = sum;
        }
      }
    }
  }
}

void Resampler::Vertical(const std::vector<float>& scratch, int channels, int y0, int y1,
                         float* out) const {
  // dst_w x src_h -> rows [y0, y1) of dst_w x dst_h, whole rows at a time (vectorises).
  const size_t row_floats = size_t(dst_w_) * channels;
  for (int y = y0; y < y1; ++y, out += row_floats) {
    const int* idx = &y_.index[size_t(y) * y_.taps];
    const float* w = &y_.weight[size_t(y) * y_.taps];
    const float* first = scratch.data() + size_t(idx[0]) * row_floats;
    for (size_t i = 0; i < row_floats; ++i) out[i] = w[0] * first[i];
    for (int t = 1; t < y_.taps; ++t) {
      const float* in = scratch.data() + size_t(idx[t]) * row_floats;
      const float wt = w[t];
      for (size_t i = 0; i < row_floats; ++i) out[i] += wt * in[i];
    }
    for (size_t i = 0; i < row_floats; ++i) out[i] = std::max(0.0f, out[i]);
  }
}

namespace {

// The tap of largest weight of destination pixel i on one axis (the first of equals).
int NearestTap(const std::vector<int>& index, const std::vector<float>& weight, int taps, int i) {
  int best = 0;
  for (int t = 1; t < taps; ++t) {
    if (weight[size_t(i) * taps + t] > weight[size_t(i) * taps + best]) best = t;
  }
  return index[size_t(i) * taps + best];
}

}  // namespace

void Resampler::ApplyNearest(const ImageF& src, ImageF* dst) const {
  dst->Reshape(dst_w_, dst_h_, 1);
  std::vector<int> columns(dst_w_);
  for (int x = 0; x < dst_w_; ++x) columns[x] = NearestTap(x_.index, x_.weight, x_.taps, x);
  for (int y = 0; y < dst_h_; ++y) {
    const float* row = src.Pixel(0, NearestTap(y_.index, y_.weight, y_.taps, y));
    float* out = dst->Pixel(0, y);
    for (int x = 0; x < dst_w_; ++x) out[x] = row[columns[x]];
  }
}

void Resampler::DepthEdges(const ImageF& depth, double span, std::vector<uint32_t>* pixels) const {
  float z[64];
  for (int y = 0; y < dst_h_; ++y) {
    for (int x = 0; x < dst_w_; ++x) {
      int n = 0;
      for (int ty = 0; ty < y_.taps; ++ty) {
        if (y_.weight[size_t(y) * y_.taps + ty] == 0) continue;
        const float* row = depth.Pixel(0, y_.index[size_t(y) * y_.taps + ty]);
        for (int tx = 0; tx < x_.taps && n < 64; ++tx) {
          if (x_.weight[size_t(x) * x_.taps + tx] == 0) continue;
          z[n++] = row[x_.index[size_t(x) * x_.taps + tx]];
        }
      }
      if (n > 0 && !OneSurface(z, n, span)) pixels->push_back(uint32_t(size_t(y) * dst_w_ + x));
    }
  }
}

}  // namespace hogel
