// 2PP window resampling: partition of unity, exact nearest, linear ramps, and agreement with
// OpenImageIO's own resize filters away from the borders.
#include <gtest/gtest.h>

#include <cmath>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "pipeline/resample.h"

namespace hogel {
namespace {

ImageF Smooth(int w, int h) {
  ImageF img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = img.Pixel(x, y);
      p[0] = 0.5f + 0.4f * std::sin(0.3f * x) * std::cos(0.2f * y);
      p[1] = float(x) / w;
      p[2] = float(y) / h;
    }
  return img;
}

TEST(Resample, ConstantStaysConstant) {
  for (const std::string& filter : AllNames<Filter>()) {
    Resampler r(32, 24, 64, 48, *FromName<Filter>(filter));
    ImageF src(32, 24, 3), dst;
    std::fill(src.pixels.begin(), src.pixels.end(), 0.37f);
    std::vector<float> scratch;
    r.Apply(src, &dst, &scratch);
    ASSERT_EQ(dst.width, 64);
    ASSERT_EQ(dst.height, 48);
    for (float v : dst.pixels) ASSERT_NEAR(v, 0.37f, 1e-6f) << filter;
  }
}

TEST(Resample, NearestReplicatesPixels) {
  Resampler r(4, 2, 8, 4, Filter::kNearest);
  ImageF src = Smooth(4, 2), dst;
  std::vector<float> scratch;
  r.Apply(src, &dst, &scratch);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(dst.Pixel(x, y)[0], src.Pixel(x / 2, y / 2)[0]);
}

TEST(Resample, BilinearIsExactOnRampsInside) {
  // A linear ramp in x is reproduced exactly by the triangle filter, away from clamped edges.
  ImageF src(16, 4, 1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 16; ++x) src.Pixel(x, y)[0] = float(x);
  Resampler r(16, 4, 64, 4, Filter::kBilinear);
  ImageF dst;
  std::vector<float> scratch;
  r.Apply(src, &dst, &scratch);
  for (int x = 4; x < 60; ++x) {
    double s = (x + 0.5) * 16.0 / 64.0 - 0.5;  // destination centre in source pixels
    EXPECT_NEAR(dst.Pixel(x, 1)[0], s, 1e-5);
  }
}

TEST(Resample, NoNegativeLightFromRinging) {
  ImageF src(16, 16, 3);
  src.Pixel(8, 8)[0] = 1.0f;  // a single bright pixel rings with Lanczos
  Resampler r(16, 16, 64, 64, Filter::kLanczos3);
  ImageF dst;
  std::vector<float> scratch;
  r.Apply(src, &dst, &scratch);
  for (float v : dst.pixels) ASSERT_GE(v, 0.0f);
}

TEST(Resample, AgreesWithOpenImageIO) {
  const int sw = 40, sh = 32, dw = 160, dh = 128;
  ImageF src = Smooth(sw, sh);
  OIIO::ImageBuf in(OIIO::ImageSpec(sw, sh, 3, OIIO::TypeDesc::FLOAT), src.pixels.data());
  struct Case {
    const char* ours;
    const char* oiio;
    float width;  // 0: OIIO scales the filter's natural width to the resize itself
  };
  for (Case c : {Case{"bilinear", "triangle", 0.0f}, Case{"catmull-rom", "catmull-rom", 0.0f},
                 Case{"lanczos3", "lanczos3", 0.0f}}) {
    Resampler r(sw, sh, dw, dh, *FromName<Filter>(c.ours));
    ImageF dst;
    std::vector<float> scratch;
    r.Apply(src, &dst, &scratch);
    OIIO::ImageBuf out(OIIO::ImageSpec(dw, dh, 3, OIIO::TypeDesc::FLOAT));
    ASSERT_TRUE(OIIO::ImageBufAlgo::resize(out, in, c.oiio, c.width));
    std::vector<float> theirs(size_t(dw) * dh * 3);
    out.get_pixels(OIIO::ROI(0, dw, 0, dh, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, theirs.data());
    double max_error = 0;
    for (int y = 16; y < dh - 16; ++y)
      for (int x = 16; x < dw - 16; ++x)
        for (int k = 0; k < 3; ++k) {
          max_error = std::max(max_error, double(std::abs(dst.Pixel(x, y)[k] -
                                                          theirs[(size_t(y) * dw + x) * 3 + k])));
        }
    EXPECT_LT(max_error, 2e-3) << c.ours;
  }
}

}  // namespace
}  // namespace hogel
