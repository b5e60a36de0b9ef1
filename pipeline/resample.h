// Separable resampling of a window image to another resolution of the same window (2PP M x N ->
// printer W x H). Both grids have pixel centres uniform in window coordinates over the same
// extent, so destination pixel i sits at source coordinate (i + 1/2) * M / W - 1/2. The filter
// taps and weights depend only on the two sizes, so they are computed once per job and applied to
// every hogel: two passes of short dot products, no per-pixel kernel evaluation.
//
// Filters: nearest, bilinear (triangle), catmull-rom (cubic, B = 0, C = 1/2) and lanczos3.
// When shrinking, the kernel is widened by the ratio (proper antialiasing). Edges clamp to the
// border pixel. Results are clamped at 0: ringing must not produce negative light.
#pragma once

#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/image.h"

namespace hogel {

enum class Filter { kNearest, kBilinear, kCatmullRom, kLanczos3 };
template <>
struct EnumNames<Filter> {
  static constexpr std::array<std::pair<Filter, std::string_view>, 4> kNames{
      {{Filter::kNearest, "nearest"}, {Filter::kBilinear, "bilinear"},
       {Filter::kCatmullRom, "catmull-rom"}, {Filter::kLanczos3, "lanczos3"}}};
};

class Resampler {
 public:
  Resampler(int src_w, int src_h, int dst_w, int dst_h, Filter filter);

  // dst is resized to dst_w x dst_h with src's channel count. `scratch` is caller-owned so that
  // worker threads reuse it. Thread-safe.
  void Apply(const ImageF& src, ImageF* dst, std::vector<float>* scratch) const;

  // Bytes of the precomputed tables.
  size_t TableBytes() const;

 private:
  struct Axis {
    int taps = 0;                // taps per destination pixel (padded with zero weights)
    std::vector<int> index;      // dst * taps source indices
    std::vector<float> weight;   // dst * taps weights, summing to 1 per destination pixel
  };
  static Axis BuildAxis(int src, int dst, Filter filter);

  int src_w_, src_h_, dst_w_, dst_h_;
  Axis x_, y_;
};

}  // namespace hogel
