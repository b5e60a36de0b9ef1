// Separable resampling of a window image to another resolution of the same window (2PP M x N ->
// printer W x H). Both grids have pixel centres uniform in window coordinates over the same
// extent, so destination pixel i sits at source coordinate (i + 1/2) * M / W - 1/2. The filter
// taps and weights depend only on the two sizes, so they are computed once per job and applied to
// every hogel: two passes of short dot products, no per-pixel kernel evaluation.
//
// Filters: nearest, bilinear (triangle), catmull-rom (cubic, B = 0, C = 1/2) and lanczos3.
// When shrinking, the kernel is widened by the ratio (proper antialiasing). Edges clamp to the
// border pixel. Results are clamped at 0: ringing must not produce negative light.
//
// depth: depth-corrected reconstruction. Where the window samples a printer pixel interpolates
// from see one continuous surface (OneSurface below), bilinear; where their depths say that an
// occlusion edge or a silhouette lies between them, the printer pixel's own line is traced (the
// method does that, pipeline/methods.cpp). The samples of one hogel all start at its centre, so
// they cannot say where between them an edge lies; their depths say that it does, and the
// pixel's line, traced, places it exactly (the seed's depth correction subdivides its pencils
// wherever depths differ, down to half a pixel, for the same reason).
#pragma once

#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/image.h"
#include "pipeline/method_options.h"

namespace hogel {


// Whether the depths z[0, n) (mm along each line, +infinity for the background) of samples at most
// `span` radians apart can lie on one continuous surface: all background, or all surface with a
// spread no larger than a surface turned kEdgeSlopeDeg from facing the lines gives over that span
// (|z| span tan(kEdgeSlopeDeg), |z| the nearer depth, 0 when they straddle the plate), plus 1 um
// for surfaces on the plate. Anything else has an
// occlusion edge or a silhouette between the samples.
inline constexpr double kEdgeSlopeDeg = 75.0;
bool OneSurface(const float* z, int n, double span);

class Resampler {
 public:
  // With `margin` m > 0 the source holds m extra pixels on every side, outside the extent the
  // destination covers (a src_w x src_h source whose inner (src_w - 2m) x (src_h - 2m) pixels span
  // the destination's extent), so taps near the borders use traced pixels instead of clamping.
  Resampler(int src_w, int src_h, int dst_w, int dst_h, Filter filter, int margin = 0);

  // dst is resized to dst_w x dst_h with src's channel count. `scratch` is caller-owned so that
  // worker threads reuse it. Thread-safe.
  void Apply(const ImageF& src, ImageF* dst, std::vector<float>* scratch) const;
  // Apply in two steps, for callers that take the destination a band of rows at a time:
  // Horizontal fills `scratch` from src, then Vertical writes destination rows [y0, y1) (row-major,
  // `channels` per pixel) to `out`. Any split into bands gives Apply's values.
  void Horizontal(const ImageF& src, std::vector<float>* scratch) const;
  void Vertical(const std::vector<float>& scratch, int channels, int y0, int y1, float* out) const;
  int DestinationWidth() const { return dst_w_; }
  int DestinationHeight() const { return dst_h_; }
  // For values that must not be blended (depth): each destination pixel takes the source pixel of
  // its largest weight on each axis (the nearest one). dst is resized to dst_w x dst_h x 1; src
  // has one channel.
  void ApplyNearest(const ImageF& src, ImageF* dst) const;
  // filter = depth: appends to `pixels` (row-major destination indices, increasing) the
  // destination pixels whose taps of non-zero weight do not see OneSurface(`span`) in `depth`
  // (src_w x src_h x 1).
  void DepthEdges(const ImageF& depth, double span, std::vector<uint32_t>* pixels) const;

  // Bytes of the precomputed tables.
  size_t TableBytes() const;

 private:
  struct Axis {
    int taps = 0;               // taps per destination pixel (padded with zero weights)
    std::vector<int> index;     // dst * taps source indices
    std::vector<float> weight;  // dst * taps weights, summing to 1 per destination pixel
  };
  static Axis BuildAxis(int src, int dst, Filter filter, int margin);

  int src_w_, src_h_, dst_w_, dst_h_;
  Axis x_, y_;
};

}  // namespace hogel
