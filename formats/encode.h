// From a canonical linear-light hogel image to the pixels a printer file holds: the profile's
// orientation (flips, then clockwise rotation), grey conversion, and encoding — sRGB-encoded 8- or
// 16-bit integers, or linear half floats for EXR.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/srgb.h"  // LinearToSrgb, SrgbToLinear: the codes these files hold
#include "printers/profile.h"

namespace hogel {

// What a hogel file holds, decided once per job.
struct EncodeSpec {
  Orientation orientation;
  bool gray = false;        // one channel (Rec. 709 luminance) instead of RGB
  int bit_depth = 8;        // 8 or 16
  bool half_float = false;  // EXR: linear half floats instead of sRGB integers
  bool operator==(const EncodeSpec&) const = default;
};

struct EncodedImage {
  int width = 0;
  int height = 0;
  int channels = 3;
  int bit_depth = 8;  // 8 or 16 (16 covers uint16 and half), 32: float (depth)
  bool half_float = false;
  std::vector<uint8_t> bytes;  // row-major, interleaved, native-endian for 16-bit
  size_t RowBytes() const { return size_t(width) * channels * (bit_depth / 8); }
};

// The canonical pixel (c, r) that ends up at file pixel (x, y) of an oriented image of size w x h.
void FileToCanonical(const Orientation& o, int canonical_w, int canonical_h, int x, int y, int* c,
                     int* r);
// Its inverse: the file pixel (x, y) that canonical pixel (c, r) of a w x h canonical image lands
// on.
void CanonicalToFile(const Orientation& o, int canonical_w, int canonical_h, int c, int r, int* x,
                     int* y);
// Orients and encodes.
EncodedImage Encode(const ImageF& canonical, const EncodeSpec& spec);
// The same into `out`, reusing its storage (no fresh, zero-filled buffer per image).
void EncodeInto(const ImageF& canonical, const EncodeSpec& spec, EncodedImage* out);
// EncodeInto band by band, for images handed over in rows (common/image.h, RowSink): BeginEncode
// sizes `out` for a canonical_w x canonical_h image (its pixels unset), and EncodeRows encodes the
// canonical rows [band_y0, band_y0 + band.height) that `band` holds (canonical_w wide) into the
// file pixels they land on. Once every row is given, `out` equals EncodeInto's, byte for byte.
void BeginEncode(int canonical_w, int canonical_h, const EncodeSpec& spec, EncodedImage* out);
void EncodeRows(const ImageF& band, int band_y0, int canonical_w, int canonical_h,
                const EncodeSpec& spec, EncodedImage* out);

// Depth files (output.depth): the canonical depth image (mm along each pixel's line from the
// plate, positive behind it, +infinity where the line meets nothing), oriented like the colour
// files. EXR: one 32-bit float channel "Z" holding the depth itself. TIFF and PNG: one 16-bit
// channel, depth_mm = (code - kDepthZeroCode) * scale_mm, code 0 for the background (codes are
// clamped to 1..65535, which holds +-32767 scale_mm).
inline constexpr int kDepthZeroCode = 32768;
// The 16-bit scale for depths up to `max_abs_depth_mm` either side of the plate.
double DepthScaleMm(double max_abs_depth_mm);
EncodedImage EncodeDepth(const ImageF& canonical_depth, const Orientation& orientation,
                         bool float32, double scale_mm);
void EncodeDepthInto(const ImageF& canonical_depth, const Orientation& orientation, bool float32,
                     double scale_mm, EncodedImage* out);
// Back from a 16-bit depth code to millimetres (+infinity for code 0).
float DepthFromCode(uint16_t code, double scale_mm);

// 8-bit sRGB codes of linear values (clamped to [0, 1], NaN as 0), exactly the codes Encode
// writes. `simd`: through AVX2 where the CPU has it (two table gathers per 8 values; a block of 8
// pixels equal bit for bit to the block before reuses its codes) — the same
// codes either way (tested), so files do not depend on the machine.
void QuantizeSrgb8(const float* values, uint8_t* codes, size_t n, bool simd);
bool SrgbSimdAvailable();
// EXR's half floats of linear values (negatives and NaN as 0): Imath's rounding, through F16C where
// the CPU has it (the same bits either way, tested).
void HalfBits(const float* values, uint16_t* bits, size_t n, bool simd);

}  // namespace hogel
