// The preview's hogel-file reader: bytes of a PNG, TIFF or EXR file (the first byte picks which
// name the reader sees) decoded against a fixed 64 x 48 geometry: an image, or an InputError naming
// the file and the hogel.
#include <string>

#include "preview/hologram.h"
#include "tests/fuzz/fuzz.h"

namespace {

const hogel::PrintedHologram& Hologram() {
  static const hogel::PrintedHologram h = hogel::PrintedHologram::FromManifest("/nonexistent", R"({
    "job_hash": "x", "method": "2pp",
    "geometry": {"hogel_grid": [1, 1], "hogel_pitch_mm": 1.0,
                 "window": {"tan_half_fov": [1.0, 0.75], "canonical_size_px": [64, 48]},
                 "orientation": {"flip_x": false, "flip_y": false, "rotate_deg_clockwise": 0},
                 "file_size_px": [64, 48]},
    "pixels": {"encoding": "sRGB"},
    "files": [{"path": "h.png", "row": 0, "col": 0, "bytes": 1, "xxh3": "0000000000000000"}]})",
                                                                               false);
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hogel;
  if (size < 1) return 0;
  static const char* kNames[] = {"fuzz.png", "fuzz.tif", "fuzz.exr"};
  const std::string name = kNames[data[0] % 3];
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    ImageF image = Hologram().DecodeBytes(bytes, name, data[0] / 3 % 2, {0, 0});
    fuzz::Check(image.width == 64 && image.height == 48, "a decoded image of the wrong size");
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
  return 0;
}
