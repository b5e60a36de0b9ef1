// Hogel files written and read back (through OpenImageIO, an independent reader), orientation at
// write time, sRGB quantisation, atomic writes, manifests, journals and stats.
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <thread>
#include <type_traits>

#include <OpenImageIO/imageio.h>

#include "common/binary.h"
#include "common/error.h"
#include "common/hash.h"
#include "formats/encode.h"
#include "formats/hogel_writer.h"
#include "formats/image_files.h"
#include "formats/lightfield.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/pyramid.h"
#include "formats/stats_file.h"
#include "tests/test_util.h"

#include <nlohmann/json.hpp>

namespace hogel {
namespace {

namespace fs = std::filesystem;

// The test cases name formats and compressions as printer profiles do.
void Write(const std::string& path, const EncodedImage& e, const std::string& format,
           const std::string& compression, const FileTags& tags = {}) {
  WriteImageFile(path, e, *FromName<FileFormat>(format), *FromName<Compression>(compression), tags);
}
std::string Ext(const std::string& format) {
  return FormatExtension(*FromName<FileFormat>(format));
}

// A canonical image whose every pixel is distinguishable: red = column, green = row.
ImageF Labelled(int w, int h) {
  ImageF img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = img.Pixel(x, y);
      p[0] = SrgbToLinear((x + 1) / 255.0f);
      p[1] = SrgbToLinear((y + 1) / 255.0f);
      p[2] = 0.5f;
    }
  return img;
}

struct Read {
  int width = 0, height = 0, channels = 0, subimages = 0;
  std::vector<uint16_t> pixels;  // as 16-bit (8-bit values scaled by OIIO to 0..65535)
  std::vector<float> floats;
};

Read ReadBack(const std::string& path) {
  Read r;
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return r;
  const OIIO::ImageSpec& spec = in->spec();
  r.width = spec.width;
  r.height = spec.height;
  r.channels = spec.nchannels;
  r.pixels.resize(size_t(r.width) * r.height * r.channels);
  r.floats.resize(r.pixels.size());
  in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::UINT16, r.pixels.data());
  in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::FLOAT, r.floats.data());
  while (in->seek_subimage(r.subimages, 0)) ++r.subimages;
  return r;
}

TEST(Encode, QuantisationMatchesTheSrgbCurve) {
  for (int bits : {8, 16}) {
    EncodeSpec spec;
    spec.bit_depth = bits;
    ImageF img(1000, 1, 3);
    for (int i = 0; i < 3000; ++i) img.pixels[i] = std::pow(i / 2999.0f, 2.2f) * 1.05f - 0.01f;
    EncodedImage e = Encode(img, spec);
    const float max_code = bits == 16 ? 65535.0f : 255.0f;
    for (int i = 0; i < 3000; ++i) {
      int expected = int(std::round(LinearToSrgb(img.pixels[i]) * max_code));
      int got = bits == 16 ? reinterpret_cast<const uint16_t*>(e.bytes.data())[i] : e.bytes[i];
      ASSERT_LE(std::abs(got - expected), 1) << bits << "-bit value " << img.pixels[i];
    }
  }
}

// The AVX2 quantiser gives the scalar one's codes for every float in [0, 1] (a stride through all
// of them, plus every float near each of the 255 thresholds), for negatives, values above 1,
// infinities and NaN, and for runs of one pixel: files must not depend on the machine that wrote
// them.
TEST(Encode, SimdQuantisationEqualsScalar) {
  if (!SrgbSimdAvailable()) GTEST_SKIP() << "this CPU has no AVX2; only the scalar path runs";
  std::vector<float> v;
  for (uint32_t bits = 0; bits <= 0x3F800000u; bits += 61) {
    float f;
    std::memcpy(&f, &bits, 4);
    v.push_back(f);
  }
  for (int k = 0; k < 255; ++k) {  // the floats around each threshold
    float t = SrgbToLinear((float(k) + 0.5f) / 255.0f);
    for (int step = 0; step < 40; ++step) t = std::nextafter(t, 0.0f);
    for (int step = 0; step < 80; ++step, t = std::nextafter(t, 2.0f)) v.push_back(t);
  }
  for (float f : {-1.0f, -0.0f, 1.0f, 1.5f, std::numeric_limits<float>::infinity(),
                  -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::denorm_min()}) {
    v.push_back(f);
  }
  // Runs of one pixel (the AVX2 path reuses a repeated block's codes), broken now and then by a
  // single value, by a value that differs only in its last bit, or by -0 against +0.
  for (int run = 0; run < 400; ++run) {
    const float pixel[3] = {0.02f + 0.001f * float(run % 7), 0.5f, float(run % 11) / 10.0f};
    for (int k = 0; k < 3 * (5 + run % 37); ++k) v.push_back(pixel[k % 3]);
    float odd = pixel[run % 3];
    if (run % 4 == 1) odd = std::nextafter(odd, 2.0f);
    if (run % 4 == 2) odd = 0.73f;
    if (run % 4 == 3) odd = run % 8 == 3 ? -0.0f : std::numeric_limits<float>::quiet_NaN();
    v.push_back(odd);
  }
  std::vector<uint8_t> simd(v.size()), scalar(v.size());
  QuantizeSrgb8(v.data(), simd.data(), v.size(), true);
  QuantizeSrgb8(v.data(), scalar.data(), v.size(), false);
  for (size_t i = 0; i < v.size(); ++i)
    ASSERT_EQ(simd[i], scalar[i]) << "value " << v[i] << " at " << i;
  // And the scalar codes are sRGB's: round(255 * srgb(v)) within one code (float pow rounding).
  for (size_t i = 0; i < v.size(); i += 97) {
    if (!(v[i] == v[i])) continue;
    ASSERT_LE(std::abs(int(scalar[i]) - int(std::lround(LinearToSrgb(v[i]) * 255.0f))), 1) << v[i];
  }
}

// EXR's half floats through F16C are Imath's, for a stride through every float (both signs,
// denormals, overflow to infinity) and NaN.
TEST(Encode, SimdHalfFloatsEqualImath) {
  std::vector<float> v;
  for (uint64_t bits = 0; bits <= 0xFFFFFFFFull; bits += 4099) {
    float f;
    const uint32_t b = uint32_t(bits);
    std::memcpy(&f, &b, 4);
    v.push_back(f);
  }
  for (float f : {65504.0f, 65520.0f, 65519.99f, 5.96e-8f, 2.98e-8f, 1.0f, 0.0f}) v.push_back(f);
  std::vector<uint16_t> simd(v.size()), scalar(v.size());
  HalfBits(v.data(), simd.data(), v.size(), true);
  HalfBits(v.data(), scalar.data(), v.size(), false);
  for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(simd[i], scalar[i]) << "value " << v[i];
}

// CanonicalToFile undoes FileToCanonical for every orientation a profile can name (the preview
// reads single pixels through it).
TEST(Encode, CanonicalToFileIsTheInverse) {
  for (int rotate : {0, 90, 180, 270})
    for (bool fx : {false, true})
      for (bool fy : {false, true}) {
        Orientation o;
        o.rotate_deg = rotate;
        o.flip_x = fx;
        o.flip_y = fy;
        const int cw = 5, ch = 3;
        const bool swap = rotate == 90 || rotate == 270;
        const int file_w = swap ? ch : cw, file_h = swap ? cw : ch;
        for (int r = 0; r < ch; ++r)
          for (int c = 0; c < cw; ++c) {
            int x, y, c2, r2;
            CanonicalToFile(o, cw, ch, c, r, &x, &y);
            ASSERT_TRUE(x >= 0 && x < file_w && y >= 0 && y < file_h) << rotate << fx << fy;
            FileToCanonical(o, cw, ch, x, y, &c2, &r2);
            ASSERT_EQ(c2, c) << rotate << fx << fy;
            ASSERT_EQ(r2, r) << rotate << fx << fy;
          }
      }
}

TEST(Encode, FlipsAndRotationsMoveThePixelsTheProfileSays) {
  const int w = 5, h = 3;
  ImageF img = Labelled(w, h);
  struct Case {
    Orientation o;
    int fw, fh;
    std::function<std::pair<int, int>(int, int)> canonical_of;  // file (x, y) -> canonical (c, r)
  };
  std::vector<Case> cases = {
      {{false, false, 0},
       w,
       h,
       [](int x, int y) {
         return std::pair{x, y};
       }},
      {{true, false, 0},
       w,
       h,
       [&](int x, int y) {
         return std::pair{w - 1 - x, y};
       }},
      {{false, true, 0},
       w,
       h,
       [&](int x, int y) {
         return std::pair{x, h - 1 - y};
       }},
      {{false, false, 180},
       w,
       h,
       [&](int x, int y) {
         return std::pair{w - 1 - x, h - 1 - y};
       }},
      // Clockwise 90: the file's top row is the canonical left column read bottom to top.
      {{false, false, 90},
       h,
       w,
       [&](int x, int y) {
         return std::pair{y, h - 1 - x};
       }},
      {{false, false, 270},
       h,
       w,
       [&](int x, int y) {
         return std::pair{w - 1 - y, x};
       }},
      {{true, false, 90},
       h,
       w,
       [&](int x, int y) {
         return std::pair{w - 1 - y, h - 1 - x};
       }},
  };
  for (const Case& c : cases) {
    EncodeSpec spec;
    spec.orientation = c.o;
    EncodedImage e = Encode(img, spec);
    ASSERT_EQ(e.width, c.fw);
    ASSERT_EQ(e.height, c.fh);
    for (int y = 0; y < c.fh; ++y)
      for (int x = 0; x < c.fw; ++x) {
        auto [col, row] = c.canonical_of(x, y);
        const uint8_t* p = &e.bytes[(size_t(y) * c.fw + x) * 3];
        EXPECT_EQ(p[0], col + 1) << "rotate " << c.o.rotate_deg << " flip_x " << c.o.flip_x;
        EXPECT_EQ(p[1], row + 1);
      }
  }
}

// The rows of an image, [y0, y0 + n), as a band of their own.
ImageF Band(const ImageF& img, int y0, int n) {
  ImageF band(img.width, n, img.channels);
  std::copy(img.Pixel(0, y0), img.Pixel(0, y0) + band.pixels.size(), band.pixels.begin());
  return band;
}

// Encoding an image band by band (as the file writer does with rows handed over by the resampler)
// gives EncodeInto's bytes for every orientation, channel layout and bit depth, whatever the
// bands' heights.
TEST(Encode, BandsGiveTheWholeImagesBytes) {
  ImageF img(37, 23, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = float((i * 53) % 211) / 190.0f - 0.05f;
  for (int rotate : {0, 90, 180, 270})
    for (bool fx : {false, true})
      for (bool fy : {false, true})
        for (int kind = 0; kind < 4; ++kind) {  // 8-bit RGB, 16-bit RGB, 8-bit grey, half RGB
          EncodeSpec spec;
          spec.orientation = {fx, fy, rotate};
          spec.bit_depth = kind == 1 || kind == 3 ? 16 : 8;
          spec.gray = kind == 2;
          spec.half_float = kind == 3;
          const EncodedImage whole = Encode(img, spec);
          for (int rows : {1, 5, 16, 23}) {
            SCOPED_TRACE(testing::Message() << "rotate " << rotate << " flips " << fx << fy
                                            << " kind " << kind << " bands of " << rows);
            EncodedImage banded;
            BeginEncode(img.width, img.height, spec, &banded);
            std::fill(banded.bytes.begin(), banded.bytes.end(),
                      uint8_t(0xA5));  // no byte left unset
            for (int y0 = 0; y0 < img.height; y0 += rows) {
              EncodeRows(Band(img, y0, std::min(rows, img.height - y0)), y0, img.width, img.height,
                         spec, &banded);
            }
            ASSERT_EQ(banded.width, whole.width);
            ASSERT_EQ(banded.height, whole.height);
            ASSERT_EQ(banded.channels, whole.channels);
            ASSERT_EQ(banded.bit_depth, whole.bit_depth);
            ASSERT_TRUE(banded.bytes == whole.bytes);
          }
        }
}

TEST(Files, EveryFormatReadsBackExactly) {
  test::TempDir dir;
  ImageF img = Labelled(40, 30);
  struct Case {
    std::string format, compression;
    int bits;
  };
  for (Case c : {Case{"tiff", "none", 8}, Case{"tiff", "lzw", 8}, Case{"tiff", "deflate", 16},
                 Case{"png", "deflate", 8}, Case{"png", "deflate", 16}, Case{"exr", "zip", 16},
                 Case{"exr", "none", 16}}) {
    EncodeSpec spec;
    spec.bit_depth = c.bits;
    spec.half_float = c.format == "exr";
    EncodedImage e = Encode(img, spec);
    std::string path =
        dir.File("img_" + c.compression + std::to_string(c.bits) + "." + Ext(c.format));
    Write(path, e, c.format, c.compression);
    Read r = ReadBack(path);
    ASSERT_EQ(r.width, 40);
    ASSERT_EQ(r.height, 30);
    ASSERT_EQ(r.channels, 3);
    for (size_t i = 0; i < r.pixels.size(); ++i) {
      if (c.format == "exr") {
        ASSERT_NEAR(r.floats[i], img.pixels[i], 2e-3f * img.pixels[i] + 1e-4f);
      } else if (c.bits == 8) {
        ASSERT_EQ(r.pixels[i], e.bytes[i] * 257) << c.format << " " << c.compression;
      } else {
        ASSERT_EQ(r.pixels[i], reinterpret_cast<const uint16_t*>(e.bytes.data())[i]);
      }
    }
    // Deterministic: the same image gives the same bytes.
    std::string again = path + ".again." + Ext(c.format);
    Write(again, e, c.format, c.compression);
    EXPECT_EQ(HashFile(path), HashFile(again)) << c.format;
  }
}

// A writer's spec for the hogels of `rect`, with depth files (16-bit deflate TIFF).
OutputSpec WriterSpec(const std::string& format, const std::string& compression, int bits,
                      Layout layout, HogelRect rect) {
  OutputSpec spec;
  spec.layout = layout;
  spec.pattern = layout == Layout::kPerRow ? "row_{row:03}.{ext}" : "h_{col:02}_{row:02}.{ext}";
  spec.format = *FromName<FileFormat>(format);
  spec.compression = *FromName<Compression>(compression);
  spec.encode.bit_depth = bits;
  spec.encode.half_float = format == "exr";
  spec.grid_nx = rect.col1;
  spec.rect = rect;
  spec.software = "hogel test";
  spec.job_hash = "0123456789abcdef";
  spec.depth.enabled = true;
  spec.depth.format = FileFormat::kTiff;
  spec.depth.compression = Compression::kDeflate;
  spec.depth.scale_mm = DepthScaleMm(100);
  return spec;
}

// Files are built in memory and checksummed on their way out (no read-back pass): the sizes and
// checksums the writer records must be those of the files on disk, for every format and
// compression, for per-row files (written through libtiff's descriptor) and depth files, and for a
// small file that follows a larger one through the same thread's reused buffer.
TEST(Files, RecordedChecksumsAreThoseOfTheFilesOnDisk) {
  struct Case {
    std::string format, compression;
    int bits;
    Layout layout;
  };
  for (Case c :
       {Case{"tiff", "none", 8, Layout::kPerHogel}, Case{"tiff", "lzw", 8, Layout::kPerHogel},
        Case{"tiff", "deflate", 16, Layout::kPerHogel},
        Case{"png", "deflate", 8, Layout::kPerHogel}, Case{"png", "deflate", 16, Layout::kPerHogel},
        Case{"exr", "zip", 16, Layout::kPerHogel}, Case{"exr", "none", 16, Layout::kPerHogel},
        Case{"tiff", "lzw", 8, Layout::kPerRow}}) {
    SCOPED_TRACE(c.format + " " + c.compression + " " + std::to_string(c.bits));
    test::TempDir dir;
    OutputDir out = OutputDir::Open(dir.Path(), false);
    OutputSpec spec = WriterSpec(c.format, c.compression, c.bits, c.layout, {0, 0, 3, 2});
    spec.depth.format = c.format == "exr" ? FileFormat::kExr : FileFormat::kTiff;
    spec.depth.compression = c.format == "exr" ? Compression::kZip : Compression::kDeflate;
    {
      Journal journal(out, kJournalName, spec.job_hash);
      HogelFileWriter writer(spec, out, &journal);
      for (int r = 0; r < 2; ++r)
        for (int col = 0; col < 3; ++col) {
          // Sizes vary, largest first, so later files reuse a buffer that held more.
          const int w = 48 - 8 * col - 4 * r, h = 36 - 6 * col;
          ImageF depth(w, h, 1);
          for (size_t i = 0; i < depth.pixels.size(); ++i) depth.pixels[i] = float(i % 97) - 40.0f;
          if (c.layout == Layout::kPerRow) {
            writer.Consume({col, r}, Labelled(40, 30), &depth);  // a row's pages share one size
            continue;
          }
          writer.Consume({col, r}, Labelled(w, h), &depth);
        }
    }
    const std::vector<ManifestEntry> entries = ParseJournal(
        test::ReadText(dir.File(kJournalName)), "journal", spec.job_hash, GridBounds{3, 2});
    ASSERT_EQ(entries.size(), c.layout == Layout::kPerRow ? 4u : 12u);
    for (const ManifestEntry& e : entries) {
      EXPECT_EQ(e.bytes, int64_t(fs::file_size(dir.File(e.path)))) << e.path;
      EXPECT_EQ(e.xxh3, HashHex(HashFile(dir.File(e.path)))) << e.path;
    }
  }
}

// A hogel handed to the writer in bands of rows (BeginRows, the RowSink, EndRows: what the render
// loop does for 2pp and dpp) gives the files, pyramid and depth files, sizes and checksums that
// Consume gives for the whole image, for per-hogel and per-row layouts.
TEST(Files, RowsAsTheyComeWriteTheFilesOfWholeImages) {
  struct Case {
    std::string format, compression;
    int bits;
    bool gray;
    Layout layout;
  };
  for (Case c : {Case{"tiff", "lzw", 8, false, Layout::kPerHogel},
                 Case{"png", "deflate", 16, true, Layout::kPerHogel},
                 Case{"exr", "zip", 16, false, Layout::kPerHogel},
                 Case{"tiff", "deflate", 8, false, Layout::kPerRow}}) {
    SCOPED_TRACE(c.format + " " + c.compression);
    std::vector<std::vector<ManifestEntry>> runs;
    for (bool rows : {false, true}) {
      test::TempDir dir;
      OutputDir out = OutputDir::Open(dir.Path(), false);
      OutputSpec spec = WriterSpec(c.format, c.compression, c.bits, c.layout, {0, 0, 2, 2});
      spec.encode.gray = c.gray;
      spec.encode.orientation = {true, false, 90};
      spec.pyramid_factors = PyramidFactors(64, 40);  // 4 only: 40 / 16 is not whole
      {
        Journal journal(out, kJournalName, spec.job_hash);
        HogelFileWriter writer(spec, out, &journal);
        for (HogelIndex h : spec.rect.Hogels()) {
          ImageF img(64, 40, 3), depth(64, 40, 1);
          for (size_t i = 0; i < img.pixels.size(); ++i) {
            img.pixels[i] = float((i * 31 + h.col * 7 + h.row * 3) % 199) / 180.0f;
          }
          for (size_t i = 0; i < depth.pixels.size(); ++i) depth.pixels[i] = float(i % 89) - 30.0f;
          if (!rows) {
            writer.Consume(h, img, &depth);
            continue;
          }
          RowSink* sink = writer.BeginRows(h, 0);
          ASSERT_NE(sink, nullptr);
          sink->Begin(img.width, img.height, 3);
          for (int y0 = 0; y0 < img.height; y0 += kBandRows) {
            sink->Rows(y0, Band(img, y0, std::min(kBandRows, img.height - y0)));
          }
          writer.EndRows(h, 0, &depth);
        }
        if (rows) {  // no rows, missing rows, rows out of order: refused, nothing written
          EXPECT_THROW(writer.EndRows({1, 1}, 0, nullptr), std::logic_error);
          ImageF band(64, kBandRows, 3);
          RowSink* sink = writer.BeginRows({1, 1}, 0);
          sink->Begin(64, 40, 3);
          sink->Rows(0, band);
          EXPECT_THROW(writer.EndRows({1, 1}, 0, nullptr), std::logic_error);
          EXPECT_THROW(sink->Rows(2 * kBandRows, band), std::logic_error);
        }
      }
      runs.push_back(ParseJournal(test::ReadText(dir.File(kJournalName)), "journal", spec.job_hash,
                                  GridBounds{2, 2}));
      for (const ManifestEntry& e : runs.back()) {
        EXPECT_EQ(e.xxh3, HashHex(HashFile(dir.File(e.path)))) << e.path;
      }
    }
    ASSERT_EQ(runs[0].size(), c.layout == Layout::kPerRow ? 2u * 2 + 4 : 4u * 3);
    ASSERT_EQ(runs[0].size(), runs[1].size());
    auto key = [](std::vector<ManifestEntry> v) {
      std::vector<std::string> out;
      for (const ManifestEntry& e : v)
        out.push_back(e.path + " " + std::to_string(e.bytes) + " " + e.xxh3);
      std::sort(out.begin(), out.end());
      return out;
    };
    EXPECT_EQ(key(runs[0]), key(runs[1]));
  }
}

// A file written after a larger one, through the same thread's buffer, has exactly the bytes it
// has when it is the first file a thread writes.
TEST(Files, AReusedBufferLeavesNoTraceOfTheFileBefore) {
  for (const char* format : {"tiff", "png", "exr"}) {
    test::TempDir dir;
    EncodeSpec spec;
    spec.half_float = std::string(format) == "exr";
    const EncodedImage small = Encode(Labelled(20, 10), spec), big = Encode(Labelled(90, 70), spec);
    const std::string compression = std::string(format) == "exr"   ? "zip"
                                    : std::string(format) == "png" ? "deflate"
                                                                   : "lzw";
    std::thread fresh(
        [&] { Write(dir.File(std::string("first.") + Ext(format)), small, format, compression); });
    fresh.join();
    std::thread reused([&] {
      Write(dir.File(std::string("big.") + Ext(format)), big, format, compression);
      Write(dir.File(std::string("after.") + Ext(format)), small, format, compression);
    });
    reused.join();
    EXPECT_EQ(test::ReadText(dir.File(std::string("first.") + Ext(format))),
              test::ReadText(dir.File(std::string("after.") + Ext(format))))
        << format;
  }
}

TEST(Files, FilesSayWhatTheyAre) {
  test::TempDir dir;
  FileTags tags{"hogel 9.9",
                {{"job_hash", "00112233aabbccdd"}, {"hogel_col", "3"}, {"hogel_row", "4"}}};
  for (const std::string format : {"tiff", "png", "exr"}) {
    EncodeSpec spec;
    spec.half_float = format == "exr";
    spec.bit_depth = format == "exr" ? 16 : 8;
    EncodedImage e = Encode(Labelled(8, 6), spec);
    const std::string path = dir.File("tagged." + Ext(format));
    Write(path, e, format, format == "png" ? "deflate" : "none", tags);
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in) << format;
    const OIIO::ImageSpec& s = in->spec();
    if (format == "tiff") {
      EXPECT_EQ(s.get_string_attribute("Software"), "hogel 9.9");
      EXPECT_EQ(s.get_string_attribute("ImageDescription"),
                "job_hash=00112233aabbccdd; hogel_col=3; hogel_row=4");
    } else if (format == "png") {
      EXPECT_EQ(s.get_string_attribute("Software"), "hogel 9.9");
      EXPECT_EQ(s.get_string_attribute("job_hash"), "00112233aabbccdd");
      EXPECT_EQ(s.get_string_attribute("hogel_row"), "4");
    } else {
      EXPECT_EQ(s.get_string_attribute("software"), "hogel 9.9");
      EXPECT_EQ(s.get_string_attribute("hogel:job_hash"), "00112233aabbccdd");
      EXPECT_EQ(s.get_string_attribute("hogel:hogel_col"), "3");
    }
    // No timestamps: the same image and tags give the same bytes.
    const std::string again = dir.File("again." + Ext(format));
    Write(again, e, format, format == "png" ? "deflate" : "none", tags);
    EXPECT_EQ(HashFile(path), HashFile(again)) << format;
  }
}

TEST(Files, GrayAndMultiPage) {
  test::TempDir dir;
  EncodeSpec spec;
  spec.gray = true;
  std::vector<EncodedImage> pages;
  for (int i = 0; i < 5; ++i) pages.push_back(Encode(Labelled(8 + 0, 6), spec));
  WriteMultiPageTiff(dir.File("row.tif"), pages, Compression::kLzw);
  Read r = ReadBack(dir.File("row.tif"));
  EXPECT_EQ(r.channels, 1);
  EXPECT_EQ(r.subimages, 5);
}

TEST(Files, FailedWritesLeaveNoFinalFile) {
  test::TempDir dir;
  EncodedImage e = Encode(Labelled(8, 8), EncodeSpec{});
  // An unwritable folder (root ignores permissions, so use a path under a regular file).
  test::WriteText(dir.File("plain"), "x");
  EXPECT_THROW(Write(dir.File("plain/sub/h.tif"), e, "tiff", "none"), RuntimeError);
  EXPECT_THROW(Write(dir.File("plain/h.png"), e, "png", "deflate"), RuntimeError);
  EXPECT_THROW(WriteFileAtomically(dir.File("plain/m.json"), "{}"), RuntimeError);
}

TEST(Files, FullDiskIsAnErrorAndLeavesNothing) {
  test::TempDir dir;
  std::string mnt = dir.File("small");
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=256k") != 0) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root); full-disk test skipped";
  }
  // Noise, so that no format can compress it below the 256 kB of the disk.
  ImageF noise(400, 400, 3);
  uint32_t state = 12345;
  for (float& v : noise.pixels) {
    state = state * 1664525u + 1013904223u;
    v = float(state >> 8) / float(1 << 24);
  }
  for (const std::string format : {"tiff", "png", "exr"}) {
    EncodeSpec spec;
    spec.half_float = format == "exr";
    EncodedImage e = Encode(noise, spec);
    std::string path = mnt + "/h." + Ext(format);
    try {
      Write(path, e, format, "none");
      ADD_FAILURE() << format << " write to a full disk succeeded";
    } catch (const RuntimeError& err) {
      EXPECT_NE(std::string(err.what()).find(path), std::string::npos) << err.what();
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_FALSE(fs::exists(path + kTempSuffix));
  }
  umount(mnt.c_str());
}

TEST(Manifest, JournalRoundTripsAndSurvivesATornLine) {
  test::TempDir dir;
  OutputDir out = OutputDir::Open(dir.Path(), false);
  const GridBounds grid{12, 4};
  ManifestEntry a{"r0/h0.tif", 0, 0, 1, 1234, "0123456789abcdef"};
  ManifestEntry b{"row1.tif", 1, 2, 9, 99, "fedcba9876543210"};
  ManifestEntry c{"lightfield/0001/0003.hls",  1, 3, 4, 48, "00000000000000ff",
                  FileKind::kLightFieldSamples};
  {
    Journal j(out, kJournalName, "hash1");
    j.Append(a);
    j.Append(b);
    j.Append(c);
  }
  std::string text = test::ReadText(dir.File(kJournalName));
  text += "{\"path\": \"torn";
  EXPECT_EQ(ParseJournal(text, "j", "hash1", grid), (std::vector<ManifestEntry>{a, b, c}));
  EXPECT_THROW(ParseJournal(text, "j", "other", grid), RuntimeError);
  EXPECT_EQ(ParseJournal(text, "j", kAnyJob, grid).size(), 3u);
  // A header without a file pattern (as version 2 wrote): entries are checked against the grid
  // and the parts it has, not their paths.
  ManifestHeader header;
  header.provenance.job_hash = "hash1";
  header.grid_nx = grid.nx;
  header.grid_ny = grid.ny;
  header.layout = Layout::kPerRow;
  header.lightfield = true;
  const std::string manifest = ManifestText(header, {c, b, a});
  EXPECT_EQ(ReadManifest(manifest, "m", "hash1").entries, (std::vector<ManifestEntry>{a, b, c}));
  EXPECT_EQ(ReadManifest(manifest, "m").header, header);
  EXPECT_THROW(ReadManifest(manifest, "m", "other"), RuntimeError);
  // The printer's files under "files", kept light fields apart, coverage from the files.
  nlohmann::json m = nlohmann::json::parse(manifest);
  EXPECT_EQ(m["files"].size(), 2u);
  EXPECT_EQ(m["lightfield"]["files"].size(), 1u);
  EXPECT_EQ(m["hogels_in_this_output"]["hogels"], 8);
  EXPECT_TRUE(ParseJournal("", "j", "x", grid).empty());
}

TEST(Manifest, CoverageDescribesExactlyTheListedHogels) {
  std::vector<ManifestEntry> files;
  // Rows 0-5 of columns 0-11, then rows 6-11 of columns 0-5: an L shape, as two rectangles.
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < (r < 6 ? 12 : 6); ++c)
      files.push_back({"f", r, c, c + 1, 1, "0000000000000000"});
  nlohmann::json cov = Coverage(files);
  EXPECT_EQ(cov["hogels"], 108);
  ASSERT_EQ(cov["rectangles"].size(), 2u);
  EXPECT_EQ(cov["rectangles"][0]["cols"], nlohmann::json({0, 12}));
  EXPECT_EQ(cov["rectangles"][0]["rows"], nlohmann::json({0, 6}));
  EXPECT_EQ(cov["rectangles"][1]["cols"], nlohmann::json({0, 6}));
  EXPECT_EQ(cov["rectangles"][1]["rows"], nlohmann::json({6, 12}));
}

TEST(Manifest, CountsAndPathsAreBoundedByTheGrid) {
  const GridBounds grid{12, 12};
  const std::string header = "{\"job_hash\": \"h\"}\n";
  auto rejects = [&](const std::string& line, const std::string& fragment) {
    try {
      ParseJournal(header + line + "\n", "out/manifest.journal", "h", grid);
      ADD_FAILURE() << "accepted " << line;
    } catch (const RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find("manifest.journal:2"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string tail = ", \"bytes\": 1, \"xxh3\": \"0123456789abcdef\"}";
  rejects("{\"path\": \"a.tif\", \"row\": 0, \"cols\": [0, 2e9]" + tail, "expected an integer");
  rejects("{\"path\": \"a.tif\", \"row\": 0, \"cols\": [0, 2000000000]" + tail, "1..12");
  rejects("{\"path\": \"a.tif\", \"row\": 12, \"col\": 0" + tail, "0..11");
  rejects("{\"path\": \"a.tif\", \"row\": -1, \"col\": 0" + tail, "0..11");
  rejects("{\"path\": \"../x.tif\", \"row\": 0, \"col\": 0" + tail, "plain relative path");
  rejects("{\"path\": \"/etc/passwd\", \"row\": 0, \"col\": 0" + tail, "plain relative path");
  rejects("{\"path\": \"a.tif\", \"row\": 0, \"col\": 0, \"bytes\": 1, \"xxh3\": \"zz\"}",
          "16 hex");
  rejects("[1, 2]", "JSON object");
  // A corrupt line in the middle is an error; only a torn last line is forgiven.
  EXPECT_THROW(
      ParseJournal(header + "{oops\n{\"path\": \"a.tif\", \"row\": 0, \"col\": 0" + tail + "\n",
                   "j", "h", grid),
      RuntimeError);
}

TEST(OutputDir, NeverFollowsALinkBelowTheFolder) {
  test::TempDir dir;
  const std::string victim = dir.File("victim");
  fs::create_directories(victim);
  test::WriteText(victim + "/precious.tif", "keep me");
  fs::create_directories(dir.File("out"));
  fs::create_directory_symlink(victim, dir.File("out/row_000"));
  OutputDir out = OutputDir::Open(dir.File("out"), false);
  // Writing through the linked folder, reading and removing through it: all refused.
  try {
    out.WriteAtomically("row_000/precious.tif", "overwritten");
    ADD_FAILURE() << "wrote through a link";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
  }
  EXPECT_THROW(out.RemoveFile("row_000/precious.tif"), RuntimeError);
  EXPECT_FALSE(out.Inspect("row_000/precious.tif"));
  EXPECT_EQ(test::ReadText(victim + "/precious.tif"), "keep me");
  // A link at the temporary name (dangling, or to a file outside) is never written through.
  fs::create_symlink(victim + "/new.tif", dir.File("out/a.tif.partial"));
  fs::create_symlink(victim + "/precious.tif", dir.File("out/b.tif.partial"));
  EXPECT_THROW(out.WriteAtomically("a.tif", "x"), RuntimeError);
  EXPECT_THROW(out.WriteAtomically("b.tif", "x"), RuntimeError);
  EXPECT_FALSE(fs::exists(victim + "/new.tif"));
  EXPECT_EQ(test::ReadText(victim + "/precious.tif"), "keep me");
  // A link at a final name is replaced by the file, never written through.
  fs::create_symlink(victim + "/precious.tif", dir.File("out/c.tif"));
  out.WriteAtomically("c.tif", "mine");
  EXPECT_FALSE(fs::is_symlink(dir.File("out/c.tif")));
  EXPECT_EQ(test::ReadText(dir.File("out/c.tif")), "mine");
  EXPECT_EQ(test::ReadText(victim + "/precious.tif"), "keep me");
  // A regular file at a temporary name is a leftover: replaced.
  test::WriteText(dir.File("out/d.tif.partial"), "stale");
  out.WriteAtomically("d.tif", "fresh");
  EXPECT_EQ(test::ReadText(dir.File("out/d.tif")), "fresh");
  EXPECT_FALSE(fs::exists(dir.File("out/d.tif.partial")));
  // Removing a file removes the folders it leaves empty, and nothing else.
  out.WriteAtomically("x/y/z.tif", "1");
  out.WriteAtomically("x/keep.tif", "2");
  EXPECT_TRUE(out.RemoveFile("x/y/z.tif"));
  EXPECT_FALSE(fs::exists(dir.File("out/x/y")));
  EXPECT_TRUE(fs::exists(dir.File("out/x/keep.tif")));
}

TEST(OutputDir, LockRefusesASecondWriter) {
  test::TempDir dir;
  OutputDir out = OutputDir::Open(dir.Path(), false);
  {
    FolderLock first(out);
    EXPECT_TRUE(fs::exists(dir.File(".hogel.lock")));
    OutputDir again = OutputDir::Open(dir.Path(), false);
    try {
      FolderLock second(again);
      ADD_FAILURE() << "two locks on one folder";
    } catch (const RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find("another hogel run (pid " + std::to_string(getpid())),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(dir.File(".hogel.lock")));
  FolderLock third(out);  // free again
}

TEST(Stats, RoundTripsAndRejectsOtherVersions) {
  test::TempDir dir;
  RunStats s;
  s.job_hash = "abc";
  s.method = MethodKind::kTwoPlane;
  s.hogels = 42;
  s.samples_traced = 1 << 30;
  s.trace_thread_s = 1.25;
  WriteStats(dir.File(kStatsName), s);
  RunStats back = ReadStats(dir.File(kStatsName));
  EXPECT_EQ(back.hogels, 42);
  EXPECT_EQ(back.samples_traced, 1 << 30);
  EXPECT_DOUBLE_EQ(back.trace_thread_s, 1.25);
  test::WriteText(dir.File("v2.json"), "{\"stats_version\": 2}");
  EXPECT_THROW(ReadStats(dir.File("v2.json")), RuntimeError);
  test::WriteText(dir.File("bad.json"), "{\"stats_version\": 1}");
  EXPECT_THROW(ReadStats(dir.File("bad.json")), RuntimeError);
}

TEST(Stats, EveryFieldRoundTripsThroughJson) {
  // Each field of the table set to a value other than its default: every one is written and read.
  RunStats s;
#define HOGEL_SET(type, name, init, combine) Perturb(&s.name);
  auto Perturb = [](auto* v) {
    using T = std::remove_pointer_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::string>) {
      *v = "x";
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      *v = {"a", "b"};
    } else if constexpr (std::is_same_v<T, std::vector<int64_t>>) {
      *v = {1, 2, 3};
    } else if constexpr (std::is_enum_v<T>) {
      *v = T(1);
    } else {
      *v = T(7);
    }
  };
  HOGEL_RUN_STATS(HOGEL_SET)
#undef HOGEL_SET
  const nlohmann::json j = StatsToJson(s);
  const RunStats back = StatsFromJson(j, "stats.json");
  EXPECT_EQ(StatsToJson(back), j);
  EXPECT_EQ(back.hogels, 7);
  EXPECT_EQ(back.table_source, TableSource::kCache);
  EXPECT_EQ(j["planes"], "orthogonal");
  EXPECT_DOUBLE_EQ(j["positional_saving"].get<double>(), 0.0);  // 1 - 7 / 7
  nlohmann::json missing = j;
  missing.erase("edge_pixels");
  EXPECT_THROW(StatsFromJson(missing, "stats.json"), RuntimeError);
}

TEST(Stats, RunsCombineByEachFieldsRule) {
  RunStats a, b;
  a.job_hash = b.job_hash = "h";
  a.hogels = 3, b.hogels = 4;                              // kSum
  a.render_wall_s = 2, b.render_wall_s = 5;                // kMax
  a.adaptive_samples_min = 0, b.adaptive_samples_min = 9;  // kMinSet: 0 is unset
  a.adaptive_samples_by_level = {1, 2}, b.adaptive_samples_by_level = {10, 20, 30};
  a.table_source = TableSource::kBuilt, b.table_source = TableSource::kCache;  // kMax by order
  a.warnings = {"w1", "w2"}, b.warnings = {"w2", "w3"};                        // kUnion
  a.window_w = 16, b.window_w = 99;                                            // kFirst
  a.threads = 2, b.threads = 2;
  const RunStats m = MergeRunStats({a, b});
  EXPECT_EQ(m.hogels, 7);
  EXPECT_DOUBLE_EQ(m.render_wall_s, 5);
  EXPECT_EQ(m.adaptive_samples_min, 9);
  EXPECT_EQ(m.adaptive_samples_by_level, (std::vector<int64_t>{11, 22, 30}));
  EXPECT_EQ(m.table_source, TableSource::kBuilt);
  EXPECT_EQ(m.warnings, (std::vector<std::string>{"w1", "w2", "w3"}));
  EXPECT_EQ(m.window_w, 16);
  EXPECT_EQ(m.threads, 4);
  // A sum beyond 64 bits is an error naming the field, not a wrapped count.
  a.bytes_on_disk = b.bytes_on_disk = int64_t(1) << 62;  // twice that is 2^63
  try {
    MergeRunStats({a, b});
    ADD_FAILURE() << "an overflowing sum was accepted";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes_on_disk"), std::string::npos) << e.what();
  }
}

TEST(Manifest, HeaderRoundTripsAndEntriesAreCheckedAgainstIt) {
  ManifestHeader h;
  h.provenance = {"0123456789abcdef", "9.9.9"};
  h.warnings = {"a texture was not used"};
  h.printer = "p";
  h.method = MethodKind::kDpp;
  h.grid_nx = 4, h.grid_ny = 3;
  h.hogel_pitch_mm = 0.5;
  h.fov_x_deg = 90, h.fov_y_deg = 73.7397952917;
  h.window = Window::FromFov(h.fov_x_deg, h.fov_y_deg, 16, 12);
  h.orientation = {true, false, 90};
  h.format = FileFormat::kTiff;
  h.bit_depth = 16;
  h.layout = Layout::kPerRow;
  h.pattern = "r{row}.{ext}";
  h.depth = ManifestHeader::Depth{FileFormat::kTiff, 0.25};
  h.pyramid = ManifestHeader::Pyramid{{4}, 12.5};
  h.lightfield = true;
  EXPECT_EQ(h.FileWidth(), 12);  // a quarter turn swaps the sides
  const ManifestEntry row{"r1.tif", 1, 0, 4, 10, "0123456789abcdef"};
  const ManifestEntry depth{"depth/r1.tif", 1, 0, 4, 10, "0123456789abcdef", FileKind::kDepth};
  const ManifestEntry level{"pyramid/4/0001/0002.tif", 1, 2, 3, 10, "0123456789abcdef",
                            FileKind::kPyramid};
  const Manifest m = ReadManifest(ManifestText(h, {row, depth, level}), "m.json");
  EXPECT_EQ(m.header, h);
  EXPECT_EQ(m.entries.size(), 3u);
  // Each entry against the header: its path, its kind, a per-hogel file's one hogel.
  EXPECT_EQ(EntryProblem(h, row), "");
  ManifestEntry swapped = row;
  swapped.path = "r2.tif";
  EXPECT_NE(EntryProblem(h, swapped).find("is not the file of hogels 0-3 of row 1"),
            std::string::npos);
  ManifestHeader plain = h;
  plain.depth.reset();
  EXPECT_NE(EntryProblem(plain, depth).find("no depth"), std::string::npos);
  plain.layout = Layout::kPerHogel;
  EXPECT_NE(EntryProblem(plain, row).find("a per-hogel file listed for hogels 0-3"),
            std::string::npos);
  // A part whose files are all missing (a partial merge) keeps the text that names them.
  EXPECT_EQ(ReadManifest(ManifestText(h, {row}), "m.json").entries.size(), 1u);
  // A version-2 header (no pattern) reads, and its paths are not checked.
  nlohmann::json v2 = nlohmann::json::parse(ManifestText(h, {row}));
  v2.erase("file_pattern");
  v2["files"][0]["path"] = "anything.tif";
  EXPECT_EQ(ReadManifest(v2.dump(), "m.json").entries[0].path, "anything.tif");
  // Inconsistent geometry is refused.
  nlohmann::json bad = nlohmann::json::parse(ManifestText(h, {}));
  bad["geometry"]["file_size_px"] = {16, 12};  // not swapped
  EXPECT_THROW(ReadManifest(bad.dump(), "m.json"), InputError);
}

TEST(Pyramid, ReducedImagesAreBlockMeansOfTheClippedValues) {
  ImageF in(24, 12, 3);
  for (size_t i = 0; i < in.pixels.size(); ++i) in.pixels[i] = float((i * 37) % 101) / 80.0f - 0.1f;
  for (int f : {2, 3, 4}) {  // the unrolled cases and the general one
    ImageF out;
    ReduceImage(in, f, &out);
    ASSERT_EQ(out.width, 24 / f);
    ASSERT_EQ(out.height, 12 / f);
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x)
        for (int c = 0; c < 3; ++c) {
          double mean = 0;
          for (int dy = 0; dy < f; ++dy)
            for (int dx = 0; dx < f; ++dx) {
              mean += std::clamp(double(in.Pixel(x * f + dx, y * f + dy)[c]), 0.0, 1.0) / (f * f);
            }
          ASSERT_NEAR(out.Pixel(x, y)[c], mean, 1e-6) << f << " " << x << " " << y;
        }
  }
  // Band by band (rows as the writer receives them): the same values, bit for bit.
  for (int f : {2, 3, 4}) {
    ImageF whole, banded;
    ReduceImage(in, f, &whole);
    banded.Reshape(in.width / f, in.height / f, 3);
    for (int y0 = 0; y0 < in.height; y0 += f) ReduceRows(Band(in, y0, f), y0, f, &banded);
    EXPECT_TRUE(banded.pixels == whole.pixels) << f;
  }
  ImageF out;
  EXPECT_THROW(ReduceImage(in, 5, &out), std::logic_error);
  out.Reshape(6, 3, 3);
  EXPECT_THROW(ReduceRows(Band(in, 2, 4), 2, 4, &out), std::logic_error);  // a band off the blocks
  EXPECT_EQ(PyramidFactors(1280, 1024), (std::vector<int>{4, 16}));
  EXPECT_EQ(PyramidFactors(1920, 1080), (std::vector<int>{4}));  // 1080 / 16 is not whole
  EXPECT_EQ(PyramidPath(16, {3, 2}), "pyramid/16/0002/0003.tif");
}

DirectionTable SomeTable(int frequency = 8) {
  DirectionTable t;
  t.frequency = frequency;
  for (int i = 0; i < 50; ++i) {
    t.triangles.push_back(i * 7);
    t.xyz.insert(t.xyz.end(), {0.1f * i, -0.5f, 0.25f});
    t.solid_angles.push_back(0.01 + i * 1e-5);
  }
  return t;
}

TEST(LightField, FilesRoundTripExactly) {
  test::TempDir dir;
  DirectionTable table = SomeTable();
  uint64_t sum = WriteDirectionTable(dir.File("d.hdt"), table);
  uint64_t read_sum = 0;
  EXPECT_EQ(ReadDirectionTable(dir.File("d.hdt"), &read_sum), table);
  EXPECT_EQ(read_sum, sum);
  HogelSamples s{12, 34, sum, {}};
  for (int i = 0; i < 150; ++i) s.rgb.push_back(std::ldexp(float(i), -7) + 1e-9f * i);
  WriteHogelSamples(dir.File("h.hls"), s);
  EXPECT_EQ(ReadHogelSamples(dir.File("h.hls")), s);
}

// Expects `path` to be rejected with a message naming it and containing `fragment`.
template <typename Read>
void ExpectRejected(Read read, const std::string& path, const std::string& fragment) {
  try {
    read(path);
    ADD_FAILURE() << "accepted " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// Adaptive DPP's mixed-level leaves: constant ones in version 2, read back exactly, expanded to
// every direction, and every impossible leaf list refused even under a valid checksum.
TEST(LightField, MixedLevelLeavesRoundTripAndAreChecked) {
  HogelSamples s{3, 4, 77, {}, 10, {0, 3, 4, 8}, {5, 6, 6, 5}};
  for (int i = 0; i < 12; ++i) s.rgb.push_back(0.125f * float(i));
  const std::string bytes = EncodeHogelSamples(s);
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, kConstantLeafFileVersion);
  DirectionTable table;
  table.xyz.assign(30, 0.5f);
  const HogelSamples back = DecodeHogelSamples(bytes, "l.hls");
  EXPECT_EQ(back, s);
  const std::vector<float> expected = {
      0,    0.125f, 0.25f,  0,      0.125f, 0.25f, 0,      0.125f, 0.25f, 0.375f,
      0.5f, 0.625f, 0.75f,  0.875f, 1,      0.75f, 0.875f, 1,      0.75f, 0.875f,
      1,    0.75f,  0.875f, 1,      1.125f, 1.25f, 1.375f, 1.125f, 1.25f, 1.375f};
  EXPECT_EQ(back.PerDirection(table), expected);
  EXPECT_EQ(back.LevelPerDirection(), std::vector<uint8_t>({5, 5, 5, 6, 6, 6, 6, 6, 5, 5}));
  // Uniform samples stay version 1, what earlier builds read.
  const std::string uniform =
      EncodeHogelSamples(HogelSamples{1, 2, 3, std::vector<float>(6, 0.5f)});
  std::memcpy(&version, uniform.data() + 8, 4);
  EXPECT_EQ(version, kSampleFileVersion);
  test::TempDir dir;
  auto decode = [](const std::string& path) { DecodeHogelSamples(test::ReadText(path), path); };
  auto refused = [&](HogelSamples bad, const std::string& name, const std::string& fragment) {
    test::WriteText(dir.File(name), EncodeHogelSamples(bad));
    ExpectRejected(decode, dir.File(name), fragment);
  };
  HogelSamples bad = s;
  bad.leaf_starts = {1, 3, 4, 8};
  refused(bad, "first.hls", "expected 0 for the first and increasing starts");
  bad.leaf_starts = {0, 4, 4, 8};
  refused(bad, "order.hls", "increasing starts");
  bad.leaf_starts = {0, 3, 4, 10};
  refused(bad, "past.hls", "past the 10 directions");
  bad = s;
  bad.leaf_levels[2] = 10;
  refused(bad, "level.hls", "level 10");
  bad = s;
  bad.directions = 3;
  refused(bad, "many.hls", "4 leaves for 3 directions");
}

// Affine leaves (version 3): a gradient for each leaf of two directions or more, read back exactly;
// each direction's value is the leaf's at its first direction plus the gradient times the offset
// of the direction's xyz from the first's.
TEST(LightField, AffineLeavesRoundTripAndExpandAlongTheirGradient) {
  HogelSamples s{3, 4, 77, {0.5f, 0.25f, 1, 0.1f, 0.2f, 0.3f}, 4, {0, 3}, {5, 7}, {}};
  s.leaf_gradients = {1, 0, 0, 0, 2, 0, 0, 0, -4};  // leaf 0 only: leaf 1 is one direction
  const std::string bytes = EncodeHogelSamples(s);
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, kLeafSampleFileVersion);
  const HogelSamples back = DecodeHogelSamples(bytes, "a.hls");
  EXPECT_EQ(back, s);
  DirectionTable table;
  table.xyz = {0, 0, 1, 0.25f, 0, 1, 0, 0.5f, 0.875f, 9, 9, 9};
  const std::vector<float> expected = {0.5f, 0.25f, 1,    0.75f, 0.25f, 1,
                                       0.5f, 1.25f, 1.5f, 0.1f,  0.2f,  0.3f};
  EXPECT_EQ(back.PerDirection(table), expected);
  table.xyz.resize(9);
  EXPECT_THROW(back.PerDirection(table), std::invalid_argument);
  // A gradient count that does not match the leaves is refused, by the writer and the reader.
  HogelSamples wrong = s;
  wrong.leaf_gradients.resize(18, 0.0f);
  EXPECT_THROW(EncodeHogelSamples(wrong), std::logic_error);
  std::string edited = bytes;
  const uint64_t two = 2;
  std::memcpy(&edited[8 + 4 + 4 + 4 + 4 + 8 + 8 + 8], &two, 8);
  edited.resize(edited.size() - 8);
  edited.append(9 * sizeof(float), '\0');
  AppendChecksum(&edited);
  test::TempDir dir;
  test::WriteText(dir.File("sloped.hls"), edited);
  ExpectRejected([](const std::string& path) { DecodeHogelSamples(test::ReadText(path), path); },
                 dir.File("sloped.hls"), "announces 2 sloped leaves, but 1 leaves");
}

TEST(LightField, DirectionTablesSayLevelsInVersion1AndOtherFrequenciesInVersion2) {
  auto u32_at = [](const std::string& b, size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  // A power of two is written as the seed's level, version 1: what earlier builds wrote and read.
  const std::string level = EncodeDirectionTable(SomeTable(8));
  EXPECT_EQ(u32_at(level, 8), 1u);
  EXPECT_EQ(u32_at(level, 12), 3u);
  EXPECT_EQ(DecodeDirectionTable(level, "l.hdt").frequency, 8);
  // Any other frequency needs version 2.
  const std::string odd = EncodeDirectionTable(SomeTable(75));
  EXPECT_EQ(u32_at(odd, 8), 2u);
  EXPECT_EQ(u32_at(odd, 12), 75u);
  EXPECT_EQ(DecodeDirectionTable(odd, "o.hdt"), SomeTable(75));
  // Out-of-range resolutions are refused with the version's own words.
  auto decode = [](const std::string& path) { DecodeDirectionTable(test::ReadText(path), path); };
  test::TempDir dir;
  std::string bad = level;
  bad[12] = 10;
  test::WriteText(dir.File("level10.hdt"), bad);
  ExpectRejected(decode, dir.File("level10.hdt"), "level 10 is out of range 0..9");
  bad = odd;
  bad[12] = 1;  // 513 = 0x201; 512 is the largest frequency
  bad[13] = 2;
  test::WriteText(dir.File("f513.hdt"), bad);
  ExpectRejected(decode, dir.File("f513.hdt"), "frequency 513 is out of range 1..512");
  // One way to write each frequency: a power of two in version 2 is refused.
  bad = odd;
  bad[12] = 8;
  bad[13] = 0;
  test::WriteText(dir.File("v2level.hdt"), bad);
  ExpectRejected(decode, dir.File("v2level.hdt"), "frequency 8 is a power of two");
}

TEST(LightField, TruncatedOrAlteredFilesAreRejected) {
  test::TempDir dir;
  uint64_t sum = WriteDirectionTable(dir.File("d.hdt"), SomeTable());
  WriteHogelSamples(dir.File("h.hls"), HogelSamples{1, 2, sum, std::vector<float>(30, 0.5f)});
  auto read_table = [](const std::string& p) { ReadDirectionTable(p); };
  auto read_samples = [](const std::string& p) { ReadHogelSamples(p); };
  for (const std::string name : {"d.hdt", "h.hls"}) {
    const std::string bytes = test::ReadText(dir.File(name));
    auto read = name == "d.hdt" ? std::function<void(const std::string&)>(read_table)
                                : std::function<void(const std::string&)>(read_samples);
    test::WriteText(dir.File("cut"), bytes.substr(0, bytes.size() - 5));
    ExpectRejected(read, dir.File("cut"), "size mismatch");
    test::WriteText(dir.File("header"), bytes.substr(0, 14));
    ExpectRejected(read, dir.File("header"), "truncated");
    test::WriteText(dir.File("long"), bytes + "x");
    ExpectRejected(read, dir.File("long"), "trailing bytes");
    std::string flipped = bytes;
    flipped[40] ^= 0x10;
    test::WriteText(dir.File("flipped"), flipped);
    ExpectRejected(read, dir.File("flipped"), "corrupt");
    std::string version = bytes;
    version[8] = 9;
    test::WriteText(dir.File("version"), version);
    ExpectRejected(read, dir.File("version"), "version 9");
    test::WriteText(dir.File("other"), "P6\n1 1\n255\nabc");
    ExpectRejected(read, dir.File("other"), "bad magic");
    ExpectRejected(read, dir.File("missing"), "cannot open");
  }
  // A sample file is not a direction table and vice versa.
  ExpectRejected(read_table, dir.File("h.hls"), "bad magic");
  ExpectRejected(read_samples, dir.File("d.hdt"), "bad magic");
}

}  // namespace
}  // namespace hogel
