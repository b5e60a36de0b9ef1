// The image types that cross between pipeline stages: linear-light float pixels, row-major,
// interleaved channels, row 0 at the top. Plain data, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hogel {

struct ImageF {
  int width = 0;
  int height = 0;
  int channels = 3;
  std::vector<float> pixels;  // width * height * channels, linear light

  ImageF() = default;
  ImageF(int w, int h, int c = 3) : width(w), height(h), channels(c), pixels(size_t(w) * h * c) {}
  float* Pixel(int x, int y) { return pixels.data() + (size_t(y) * width + x) * channels; }
  const float* Pixel(int x, int y) const {
    return pixels.data() + (size_t(y) * width + x) * channels;
  }
  // Sets the size without clearing: the contents are unspecified (for writers that set every
  // pixel). Reuses the allocation when the size is unchanged.
  void Reshape(int w, int h, int c = 3) {
    width = w;
    height = h;
    channels = c;
    pixels.resize(size_t(w) * h * c);
  }
  // Sets the size and clears every pixel to 0.
  void Resize(int w, int h, int c = 3) {
    width = w;
    height = h;
    channels = c;
    pixels.assign(size_t(w) * h * c, 0.0f);
  }
};

// Hogel (col, row): col 0 at the viewer's left, row 0 at the top (printers/geometry.h).
struct HogelIndex {
  int col = 0;
  int row = 0;
  bool operator==(const HogelIndex&) const = default;
};

// A rectangle of hogels [col0, col1) x [row0, row1).
struct HogelRect {
  int col0 = 0, row0 = 0, col1 = 0, row1 = 0;
  int64_t Count() const { return int64_t(col1 - col0) * (row1 - row0); }
  bool Contains(HogelIndex h) const {
    return h.col >= col0 && h.col < col1 && h.row >= row0 && h.row < row1;
  }
  // Every hogel of the rectangle, row by row.
  std::vector<HogelIndex> Hogels() const {
    std::vector<HogelIndex> out;
    for (int r = row0; r < row1; ++r)
      for (int c = col0; c < col1; ++c) out.push_back({c, r});
    return out;
  }
  bool operator==(const HogelRect&) const = default;
};

// A hogel image handed over in bands of whole rows, top to bottom, while each band is still in
// cache: methods that produce their rows in order (2pp's resampler, dpp's gather) give them to a
// sink that encodes rows as they come, so that the W x H float image never goes to memory whole.
// Begin comes first, with the whole image's size; every band but the last has a multiple of
// kBandRows rows (a whole image is one band).
inline constexpr int kBandRows = 16;
class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void Begin(int width, int height, int channels) = 0;
  // Rows [y0, y0 + band.height) of the image; band.width and band.channels are the image's.
  virtual void Rows(int y0, const ImageF& band) = 0;
};

// Where finished hogel images go (the file writer, a test's in-memory collector, ...). The pipeline
// calls Consume() from worker threads, concurrently, each hogel exactly once: implementations must
// be thread-safe. `image` is the canonical hogel image (printers/geometry.h) in linear light;
// `depth`, when the job records depth, is the canonical W x H x 1 depth image (mm along each
// pixel's line, pipeline/ray_scene.h), else null.
class HogelSink {
 public:
  virtual ~HogelSink() = default;
  virtual void Consume(HogelIndex hogel, const ImageF& image, const ImageF* depth) = 0;
  // The same hogel in bands, for sinks that take rows as they come: BeginRows gives the RowSink
  // that the caller feeds (Begin, then every row once), and EndRows, with the depth image, has
  // the same effect as Consume would have had with the whole image. `slot` is the caller's worker
  // slot (< MaxWorkerSlots(), common/parallel.h): one hogel per slot at a time. Sinks that need
  // whole images return null (the default), and the caller uses Consume.
  virtual RowSink* BeginRows(HogelIndex /*hogel*/, int /*slot*/) { return nullptr; }
  virtual void EndRows(HogelIndex /*hogel*/, int /*slot*/, const ImageF* /*depth*/) {}
};

// The weighted sum of `n` RGB triples: out = sum of w[k] * base[3 * index[k] ...], in the order
// of k (resampling taps and gathers share it, so their sums are computed the same way).
template <typename Index>
inline void AccumulateRgb(const float* base, const Index* index, const float* w, int n,
                          float* out) {
  float r = 0, g = 0, b = 0;
  for (int k = 0; k < n; ++k) {
    const float* s = base + size_t(index[k]) * 3;
    r += w[k] * s[0];
    g += w[k] * s[1];
    b += w[k] * s[2];
  }
  out[0] = r;
  out[1] = g;
  out[2] = b;
}

}  // namespace hogel
