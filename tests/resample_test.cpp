// 2PP window resampling: partition of unity, exact nearest, linear ramps, and agreement with
// OpenImageIO's own resize filters away from the borders; every method's rows handed over as they
// come equal its whole images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "pipeline/resample.h"
#include "tests/render_util.h"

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
          max_error =
              std::max(max_error,
                       double(std::abs(dst.Pixel(x, y)[k] - theirs[(size_t(y) * dw + x) * 3 + k])));
        }
    EXPECT_LT(max_error, 2e-3) << c.ours;
  }
}

// Handed over in bands as they are computed (2pp's vertical pass, dpp's gather; the depth filter
// and kernel and direct as one band), every method gives the whole image's values bit for bit, and
// the same depth images, on the demo scene.
TEST(Render, RowsAsTheyComeAreTheWholeImages) {
  RayScene scene(test::Demo());
  const HogelGrid grid{3, 2, 3.0};
  auto dpp = [](DppKernel kernel, int supersample) {
    MethodOptions o;
    o.name = MethodKind::kDpp;
    o.frequency = 16;
    o.kernel = kernel;
    o.supersample = supersample;
    return o;
  };
  std::vector<std::pair<std::string, MethodOptions>> cases;
  MethodOptions o;
  o.name = MethodKind::kDirect;
  cases.push_back({"direct", o});
  o.name = MethodKind::kTwoPlane;
  o.window_x = 24;
  o.window_y = 18;
  cases.push_back({"2pp lanczos3", o});
  o.filter = Filter::kDepth;
  cases.push_back({"2pp depth filter", o});
  cases.push_back({"dpp linear", dpp(DppKernel::kLinear, 1)});
  cases.push_back({"dpp constant, supersample 2", dpp(DppKernel::kConstant, 2)});
  cases.push_back({"dpp depth kernel", dpp(DppKernel::kDepth, 1)});
  o = dpp(DppKernel::kLinear, 1);
  o.frequency = -1;
  o.adaptive = {5, 3, 0.02};
  cases.push_back({"adaptive dpp", o});
  for (const auto& [name, options] : cases) {
    for (bool depth : {false, true}) {
      SCOPED_TRACE(name + (depth ? ", with depth" : ""));
      const test::Rendered whole =
          test::RenderGrid(scene, options, test::TinyWindow(), grid, depth);
      const test::Rendered rows =
          test::RenderGrid(scene, options, test::TinyWindow(), grid, depth, true);
      ASSERT_EQ(whole.images.size(), 6u);
      ASSERT_EQ(rows.images.size(), 6u);
      EXPECT_EQ(rows.totals.printer_pixels, whole.totals.printer_pixels);
      for (const auto& [hogel, image] : whole.images) {
        const ImageF& banded = rows.images.at(hogel);
        ASSERT_EQ(banded.width, image.width);
        ASSERT_EQ(banded.height, image.height);
        EXPECT_EQ(std::memcmp(banded.pixels.data(), image.pixels.data(), image.pixels.size() * 4),
                  0)
            << hogel.first << "," << hogel.second;
        if (depth) {
          const ImageF& a = rows.depths.at(hogel);
          const ImageF& b = whole.depths.at(hogel);
          ASSERT_EQ(a.pixels.size(), b.pixels.size());
          EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * 4), 0);
        }
      }
    }
  }
}

}  // namespace
}  // namespace hogel
