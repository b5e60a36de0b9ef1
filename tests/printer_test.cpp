// Printer profiles (every validation rule rejected with file, line and key) and the geometry
// conventions of printers/geometry.h.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "printers/file_pattern.h"
#include "printers/geometry.h"
#include "printers/profile.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

const char* kValid = R"(name = "p"
hogel_pitch_mm = 2.0
max_hogels = [300, 300]
slm_resolution_px = [1280, 1024]
fov_deg = [110.0, 98.0]
pixel_format = "rgb"
bit_depth = 8
[orientation]
flip_x = false
rotate_deg = 0
[files]
layout = "per_hogel"
pattern = "r{row:03}/h_{row:03}_{col:03}.{ext}"
format = "tiff"
compression = "lzw"
)";

// Replaces the line that starts with `key` by `replacement`.
std::string With(const std::string& key, const std::string& replacement,
                 std::string text = kValid) {
  size_t at = text.find("\n" + key + " ") + 1;
  EXPECT_NE(at, std::string::npos) << key;
  size_t end = text.find('\n', at);
  return text.substr(0, at) + replacement + text.substr(end);
}

int LineOf(const std::string& text, const std::string& needle) {
  size_t at = text.find("\n" + needle) + 1;
  return 1 + int(std::count(text.begin(), text.begin() + at, '\n'));
}

// Loads `text` as a profile file and expects exactly one rejection naming the file, the line of
// `line_of` and the key.
void ExpectRejected(const std::string& text, const std::string& key, const std::string& line_of,
                    const std::string& fragment) {
  test::TempDir dir;
  std::string path = dir.File("printer.toml");
  test::WriteText(path, text);
  try {
    LoadPrinter(path);
    FAIL() << "accepted a profile with a bad " << key;
  } catch (const InputError& e) {
    ASSERT_GE(e.Items().size(), 1u);
    const Diagnostic& d = e.Items()[0];
    EXPECT_EQ(d.file, path);
    EXPECT_EQ(d.line, LineOf(text, line_of)) << e.what();
    EXPECT_NE(d.message.find(key), std::string::npos) << e.what();
    EXPECT_NE(d.message.find(fragment), std::string::npos) << e.what();
  }
}

TEST(Profile, ShippedProfilesLoad) {
  std::vector<std::string> names = ShippedPrinters();
  ASSERT_GE(names.size(), 3u);
  for (const std::string& name : names) {
    PrinterProfile p = LoadPrinter(FindPrinterFile(name, "."));
    EXPECT_EQ(p.name, name);
  }
  PrinterProfile seed = LoadPrinter(FindPrinterFile("seed-2mm", "."));
  EXPECT_DOUBLE_EQ(seed.hogel_pitch_mm, 2.0);
  EXPECT_EQ(seed.max_hogels_x, 300);
  EXPECT_EQ(seed.slm_width_px, 1280);
  EXPECT_EQ(seed.slm_height_px, 1024);
  EXPECT_DOUBLE_EQ(seed.fov_x_deg, 110.0);
  EXPECT_DOUBLE_EQ(seed.fov_y_deg, 98.0);
}

TEST(Profile, RoundTripsThroughToml) {
  test::TempDir dir;
  for (const std::string& name : ShippedPrinters()) {
    PrinterProfile p = LoadPrinter(FindPrinterFile(name, "."));
    test::WriteText(dir.File(name + ".toml"), PrinterToToml(p));
    EXPECT_EQ(LoadPrinter(dir.File(name + ".toml")), p) << name;
  }
}

TEST(Profile, RejectsEachBadField) {
  ExpectRejected(With("hogel_pitch_mm", "hogel_pitch_mm = 0.0"), "hogel_pitch_mm", "hogel_pitch_mm",
                 "expected a pitch in (0, 100] mm");
  ExpectRejected(With("hogel_pitch_mm", "hogel_pitch_mm = -2.0"), "hogel_pitch_mm",
                 "hogel_pitch_mm", "expected");
  ExpectRejected(With("fov_deg", "fov_deg = [180.0, 98.0]"), "fov_deg", "fov_deg", "(0, 180)");
  ExpectRejected(With("fov_deg", "fov_deg = [110.0, 0.0]"), "fov_deg", "fov_deg", "(0, 180)");
  ExpectRejected(With("fov_deg", "fov_deg = [110.0]"), "fov_deg", "fov_deg", "2 numbers");
  ExpectRejected(With("max_hogels", "max_hogels = [0, 300]"), "max_hogels", "max_hogels", "[1,");
  ExpectRejected(With("slm_resolution_px", "slm_resolution_px = [1280, 99999]"),
                 "slm_resolution_px", "slm_resolution_px", "16384");
  ExpectRejected(With("pixel_format", "pixel_format = \"cmyk\""), "pixel_format", "pixel_format",
                 "\"rgb\", \"gray\"");
  ExpectRejected(With("bit_depth", "bit_depth = 12"), "bit_depth", "bit_depth", "8 or 16");
  ExpectRejected(With("rotate_deg", "rotate_deg = 45"), "orientation.rotate_deg", "rotate_deg",
                 "0, 90, 180 or 270");
  ExpectRejected(With("flip_x", "flip_x = 1"), "orientation.flip_x", "flip_x", "true or false");
  ExpectRejected(With("format", "format = \"jpeg\""), "files.format", "format =", "\"tiff\"");
  ExpectRejected(With("compression", "compression = \"jpeg\""), "files.compression", "compression",
                 "\"none\", \"lzw\", \"deflate\"");
  ExpectRejected(With("pattern", "pattern = \"all.{ext}\""), "files.pattern", "pattern",
                 "own file");
  ExpectRejected(With("pattern", "pattern = \"{row}/{column}.{ext}\""), "files.pattern", "pattern",
                 "unknown field");
  ExpectRejected(With("pattern", "pattern = \"../{row}_{col}.{ext}\""), "files.pattern", "pattern",
                 "'..'");
  ExpectRejected(With("layout", "layout = \"per_row\"\nformat2 = 1"), "format2", "format2",
                 "unknown key");
  ExpectRejected(With("name", "name = \"p\"\ncolour = 3"), "colour", "colour", "unknown key");
  ExpectRejected(With("compression", "compression = \"zip\"", With("format", "format = \"exr\"")),
                 "bit_depth", "bit_depth", "16 for exr");
  ExpectRejected(With("hogel_pitch_mm", "hogel_pitch_mm = \"2mm\""), "hogel_pitch_mm",
                 "hogel_pitch_mm", "is a string");
  ExpectRejected(With("name", "name = \"\""), "name", "name", "needs a name");
  ExpectRejected(With("hogel_pitch_mm", "hogel_pitch_mm = 1e300"), "hogel_pitch_mm",
                 "hogel_pitch_mm", "(0, 100]");
  ExpectRejected(
      With("layout", "layout = \"per_row\"",
           With("format", "format = \"png\"", With("compression", "compression = \"deflate\""))),
      "files.layout", "layout", "needs format = \"tiff\"");
  ExpectRejected(With("layout", "layout = \"per_hex\""), "files.layout", "layout",
                 "\"per_hogel\", \"per_row\"");
}

TEST(Profile, MissingRequiredFields) {
  test::TempDir dir;
  test::WriteText(dir.File("p.toml"), "name = \"p\"\n");
  try {
    LoadPrinter(dir.File("p.toml"));
    FAIL();
  } catch (const InputError& e) {
    std::string all = e.what();
    for (const char* key : {"hogel_pitch_mm", "slm_resolution_px", "fov_deg"}) {
      EXPECT_NE(all.find(std::string("'") + key + "' is missing"), std::string::npos) << all;
    }
  }
}

TEST(Profile, ReportsAllProblemsAtOnce) {
  test::TempDir dir;
  std::string text = With("hogel_pitch_mm", "hogel_pitch_mm = -1.0");
  text = text.substr(0, text.find("fov_deg")) + "fov_deg = [200.0, 98.0]" +
         text.substr(text.find('\n', text.find("fov_deg")));
  test::WriteText(dir.File("p.toml"), text + "extra = 1\n");
  try {
    LoadPrinter(dir.File("p.toml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.Items().size(), 3u) << e.what();
  }
}

TEST(Geometry, HogelCentresFollowTheConvention) {
  HogelGrid g{4, 2, 2.0};
  // Column 0 is at the viewer's left (x < 0), row 0 at the top (y > 0).
  EXPECT_EQ(g.Center(0, 0), glm::dvec3(-3.0, 1.0, 0.0));
  EXPECT_EQ(g.Center(3, 1), glm::dvec3(3.0, -1.0, 0.0));
  HogelGrid odd{3, 3, 1.0};
  EXPECT_EQ(odd.Center(1, 1), glm::dvec3(0.0));
}

TEST(Geometry, PixelDirectionsFollowTheConvention) {
  Window w = Window::FromFov(90.0, 90.0, 4, 2);
  EXPECT_NEAR(w.tan_half_x, 1.0, 1e-12);
  // Column 0 looks left (tx < 0), row 0 looks up (ty > 0); pixel centres split the window evenly.
  glm::dvec2 t00 = w.PixelToTan(0, 0);
  EXPECT_NEAR(t00.x, -0.75, 1e-12);
  EXPECT_NEAR(t00.y, 0.5, 1e-12);
  glm::dvec2 t31 = w.PixelToTan(3, 1);
  EXPECT_NEAR(t31.x, 0.75, 1e-12);
  EXPECT_NEAR(t31.y, -0.5, 1e-12);
  glm::dvec2 back = w.TanToPixel(w.PixelToTan(2.25, 0.75));
  EXPECT_NEAR(back.x, 2.25, 1e-12);
  EXPECT_NEAR(back.y, 0.75, 1e-12);
  glm::dvec3 d = Window::Direction({0.75, -0.5});
  EXPECT_GT(d.z, 0);
  EXPECT_NEAR(glm::length(d), 1.0, 1e-12);
  EXPECT_NEAR(d.x / d.z, 0.75, 1e-12);
}

TEST(Pattern, ExpandsFields) {
  PatternFields f;
  EXPECT_EQ(ParsePattern("row_{row:03}/h_{col:04}_{index}.{ext}", &f), "");
  EXPECT_TRUE(f.has_col && f.has_row && f.has_index);
  EXPECT_EQ(ExpandPattern("row_{row:03}/h_{col:04}_{index}.{ext}", 7, 12, 1207, "tif"),
            "row_012/h_0007_1207.tif");
  EXPECT_NE(ParsePattern("{row:3}", &f), "");
  EXPECT_NE(ParsePattern("{row", &f), "");
  EXPECT_NE(ParsePattern("/abs/{row}", &f), "");
}

}  // namespace
}  // namespace hogel
