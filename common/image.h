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

// Where finished hogel images go (the file writer, a test's in-memory collector, ...). The pipeline
// calls Consume() from worker threads, concurrently, each hogel exactly once: implementations must be
// thread-safe. `image` is the canonical hogel image (printers/geometry.h) in linear light; `depth`,
// when the job records depth, is the canonical W x H x 1 depth image (mm along each pixel's line,
// pipeline/ray_scene.h), else null.
class HogelSink {
 public:
  virtual ~HogelSink() = default;
  virtual void Consume(HogelIndex hogel, const ImageF& image, const ImageF* depth) = 0;
};

}  // namespace hogel
