#include "formats/encode.h"

#include <Imath/half.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace hogel {

void FileToCanonical(const Orientation& o, int cw, int ch, int x, int y, int* c, int* r) {
  // Undo the clockwise rotation: the flipped image F (cw x ch) was rotated into the file.
  int fx, fy;
  switch (o.rotate_deg) {
    case 90:
      fx = y;
      fy = ch - 1 - x;
      break;  // file is ch x cw
    case 180:
      fx = cw - 1 - x;
      fy = ch - 1 - y;
      break;
    case 270:
      fx = cw - 1 - y;
      fy = x;
      break;  // file is ch x cw
    default:
      fx = x;
      fy = y;
      break;
  }
  *c = o.flip_x ? cw - 1 - fx : fx;
  *r = o.flip_y ? ch - 1 - fy : fy;
}

void CanonicalToFile(const Orientation& o, int cw, int ch, int c, int r, int* x, int* y) {
  // Flip into F (cw x ch), then rotate clockwise into the file: FileToCanonical run backwards.
  const int fx = o.flip_x ? cw - 1 - c : c;
  const int fy = o.flip_y ? ch - 1 - r : r;
  switch (o.rotate_deg) {
    case 90:
      *x = ch - 1 - fy;
      *y = fx;
      break;
    case 180:
      *x = cw - 1 - fx;
      *y = ch - 1 - fy;
      break;
    case 270:
      *x = fy;
      *y = cw - 1 - fx;
      break;
    default:
      *x = fx;
      *y = fy;
      break;
  }
}

namespace {

// Exact sRGB quantisation without a pow per sample. Code k is chosen when the linear value lies
// between the linear values of codes k - 1/2 and k + 1/2 (the thresholds). A table over uniform
// bins of the linear value gives the code at each bin's start; at most a few threshold comparisons
// finish the job. Same result as round(LinearToSrgb(v) * max_code), computed once per bit depth.
class SrgbQuantizer {
 public:
  explicit SrgbQuantizer(int bits) : bins_(bits == 16 ? 65536 : 4096) {
    const int max_code = (1 << bits) - 1;
    for (int k = 0; k < max_code; ++k) {
      thresholds_.push_back(SrgbToLinear((float(k) + 0.5f) / float(max_code)));
    }
    thresholds_.push_back(2.0f);  // sentinel above any clamped value
    for (int b = 0; b < bins_; ++b) {
      float start = float(b) / float(bins_);
      bin_code_.push_back(
          uint16_t(std::upper_bound(thresholds_.begin(), thresholds_.end() - 1, start) -
                   thresholds_.begin()));
    }
    if (bits == 8) {
      for (uint32_t b = 0; b <= (0x3F800000u >> 15); ++b) {
        uint32_t start_bits = b << 15;
        float start;
        std::memcpy(&start, &start_bits, 4);
        byte_code_.push_back(
            uint8_t(std::upper_bound(thresholds_.begin(), thresholds_.end() - 1, start) -
                    thresholds_.begin()));
      }
    }
    byte_code_data_ = byte_code_.data();
    thresholds_data_ = thresholds_.data();
    if (bits == 8) {
      // The AVX2 path's table: the same bins from 2^-13 (below code 0's upper threshold, 1.5e-4)
      // to 1, each with its code at the bin's start and the threshold inside it (2 when none), so
      // that two gathers from one small table finish a value.
      for (uint32_t b = kSimdFirstBin; b <= (0x3F800000u >> 15); ++b) {
        const uint8_t code = byte_code_[b];
        uint32_t end_bits = (b + 1) << 15;
        float end;
        std::memcpy(&end, &end_bits, 4);
        simd_bins_.push_back({thresholds_[code] < end ? thresholds_[code] : 2.0f, code});
      }
    }
  }
  // 8-bit codes of `n` values through the AVX2 path (requires a CPU with AVX2).
  void Quantize8Avx2(const float* values, uint8_t* codes, size_t n) const;
  uint16_t operator()(float v) const {
    if (!(v > 0.0f)) return 0;  // also NaN
    if (byte_code_data_) {
      // 8-bit: bins by the float's exponent and top 8 mantissa bits are narrower (0.4%, relative)
      // than the gap between any two thresholds (>= 0.9%), so one comparison finishes.
      uint32_t bits;
      v = std::min(v, 1.0f);
      std::memcpy(&bits, &v, 4);
      const uint8_t code = byte_code_data_[bits >> 15];
      return uint16_t(code + (v >= thresholds_data_[code]));
    }
    v = std::min(v, 1.0f);
    int bin = std::min(bins_ - 1, int(v * float(bins_)));
    uint16_t code = bin_code_[bin];
    while (thresholds_[code] <= v) ++code;
    return code;
  }

 private:
  int bins_;
  std::vector<float> thresholds_;
  std::vector<uint16_t> bin_code_;
  std::vector<uint8_t> byte_code_;  // 8-bit only: code at the start of each float-bits bin
  const uint8_t* byte_code_data_ = nullptr;
  const float* thresholds_data_ = nullptr;
  static constexpr uint32_t kSimdFirstBin = (127u - 13u) << 8;  // the bin starting at 2^-13
  struct SimdBin {
    float threshold;
    int32_t code;
  };
  std::vector<SimdBin> simd_bins_;
};

__attribute__((target("avx2"))) void SrgbQuantizer::Quantize8Avx2(const float* values,
                                                                  uint8_t* codes, size_t n) const {
  const __m256 low = _mm256_set1_ps(0x1p-13f), one = _mm256_set1_ps(1.0f);
  const __m256i first = _mm256_set1_epi32(int(kSimdFirstBin));
  const float* thresholds = &simd_bins_[0].threshold;
  const int* bin_codes = &simd_bins_[0].code;
  // Blocks of 24 values (8 RGB pixels, so that a run of one colour repeats block after block):
  // a block whose floats are bit for bit the block before's gets that block's codes, which are
  // the codes it would compute. Hogel images are mostly such runs (the background).
  __m256i previous[3] = {};
  bool have_previous = false;
  size_t i = 0;
  for (; i + 24 <= n; i += 24) {
    __m256i bits[3];
    for (int k = 0; k < 3; ++k)
      bits[k] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(values + i + 8 * k));
    if (have_previous) {
      const __m256i same =
          _mm256_and_si256(_mm256_and_si256(_mm256_cmpeq_epi32(bits[0], previous[0]),
                                            _mm256_cmpeq_epi32(bits[1], previous[1])),
                           _mm256_cmpeq_epi32(bits[2], previous[2]));
      if (_mm256_movemask_epi8(same) == -1) {
        std::memcpy(codes + i, codes + i - 24, 24);
        continue;
      }
    }
    __m256i code[4];
    for (int k = 0; k < 3; ++k) {
      // Clamped to [2^-13, 1]; max_ps returns its second operand for NaN, so NaN gives code 0.
      __m256 v = _mm256_min_ps(_mm256_max_ps(_mm256_castsi256_ps(bits[k]), low), one);
      const __m256i bin = _mm256_sub_epi32(_mm256_srli_epi32(_mm256_castps_si256(v), 15), first);
      const __m256 threshold = _mm256_i32gather_ps(thresholds, bin, sizeof(SimdBin));
      const __m256i start = _mm256_i32gather_epi32(bin_codes, bin, sizeof(SimdBin));
      const __m256i above = _mm256_castps_si256(_mm256_cmp_ps(v, threshold, _CMP_GE_OQ));
      code[k] = _mm256_sub_epi32(start, above);  // above is -1 where v >= threshold
      previous[k] = bits[k];
    }
    code[3] = _mm256_setzero_si256();
    have_previous = true;
    // 24 codes to bytes: the packs work within 128-bit lanes, the permutation restores the order.
    const __m256i bytes =
        _mm256_permutevar8x32_epi32(_mm256_packus_epi16(_mm256_packus_epi32(code[0], code[1]),
                                                        _mm256_packus_epi32(code[2], code[3])),
                                    _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7));
    alignas(32) uint8_t block[32];
    _mm256_store_si256(reinterpret_cast<__m256i*>(block), bytes);
    std::memcpy(codes + i, block, 24);
  }
  for (; i < n; ++i) codes[i] = uint8_t((*this)(values[i]));
}

const SrgbQuantizer& Quantizer(int bits) {
  static const SrgbQuantizer q8(8), q16(16);
  return bits == 16 ? q16 : q8;
}

bool HasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

}  // namespace

bool SrgbSimdAvailable() {
  return HasAvx2();
}

namespace {

bool HasF16c() {
  static const bool f16c = HasAvx2() && __builtin_cpu_supports("f16c");
  return f16c;
}

__attribute__((target("avx2,f16c"))) void HalfBitsF16c(const float* values, uint16_t* bits,
                                                       size_t n) {
  const __m256 zero = _mm256_setzero_ps();
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    // max(v, 0) with 0 as the second operand: NaN gives 0, as std::max(0.0f, v) does.
    const __m256 v = _mm256_max_ps(_mm256_loadu_ps(values + i), zero);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(bits + i),
                     _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
  }
  for (; i < n; ++i) bits[i] = Imath::half(std::max(0.0f, values[i])).bits();
}

}  // namespace

void HalfBits(const float* values, uint16_t* bits, size_t n, bool simd) {
  if (simd && HasF16c()) return HalfBitsF16c(values, bits, n);
  for (size_t i = 0; i < n; ++i) bits[i] = Imath::half(std::max(0.0f, values[i])).bits();
}

void QuantizeSrgb8(const float* values, uint8_t* codes, size_t n, bool simd) {
  const SrgbQuantizer& quantize = Quantizer(8);
  if (simd && HasAvx2()) return quantize.Quantize8Avx2(values, codes, n);
  for (size_t i = 0; i < n; ++i) codes[i] = uint8_t(quantize(values[i]));
}

EncodedImage Encode(const ImageF& img, const EncodeSpec& spec) {
  EncodedImage out;
  EncodeInto(img, spec, &out);
  return out;
}

void EncodeInto(const ImageF& img, const EncodeSpec& spec, EncodedImage* out) {
  BeginEncode(img.width, img.height, spec, out);
  EncodeRows(img, 0, img.width, img.height, spec, out);
}

void BeginEncode(int canonical_w, int canonical_h, const EncodeSpec& spec, EncodedImage* out) {
  const Orientation& o = spec.orientation;
  const bool swap = o.rotate_deg == 90 || o.rotate_deg == 270;
  out->width = swap ? canonical_h : canonical_w;
  out->height = swap ? canonical_w : canonical_h;
  out->channels = spec.gray ? 1 : 3;
  out->bit_depth = spec.half_float ? 16 : spec.bit_depth;
  out->half_float = spec.half_float;
  out->bytes.resize(size_t(out->width) * out->height * out->channels * (out->bit_depth / 8));
}

void EncodeRows(const ImageF& band, int band_y0, int canonical_w, int canonical_h,
                const EncodeSpec& spec, EncodedImage* out_image) {
  const Orientation& o = spec.orientation;
  EncodedImage& out = *out_image;
  if (band.height == 0) return;
  // The file rectangle the band's canonical rows land on: the images of two opposite corners.
  int xa, ya, xb, yb;
  CanonicalToFile(o, canonical_w, canonical_h, 0, band_y0, &xa, &ya);
  CanonicalToFile(o, canonical_w, canonical_h, canonical_w - 1, band_y0 + band.height - 1, &xb,
                  &yb);
  const int x0 = std::min(xa, xb), x1 = std::max(xa, xb) + 1;
  const int y0 = std::min(ya, yb), y1 = std::max(ya, yb) + 1;
  const int span = x1 - x0;
  const SrgbQuantizer& quantize = Quantizer(spec.bit_depth);
  // Locals, not spec fields: byte stores may alias anything, so the compiler would reload fields.
  const bool gray = spec.gray, half = spec.half_float, wide = spec.bit_depth == 16;
  const int channels = out.channels;
  uint8_t* const u8 = out.bytes.data();
  uint16_t* const u16 = reinterpret_cast<uint16_t*>(out.bytes.data());
  thread_local std::vector<float> row;
  row.resize(size_t(span) * 3);
  for (int y = y0; y < y1; ++y) {
    // Along a file row the canonical pixel moves by a constant step.
    int c0, r0, c1 = 0, r1 = 0;
    FileToCanonical(o, canonical_w, canonical_h, x0, y, &c0, &r0);
    if (span > 1) FileToCanonical(o, canonical_w, canonical_h, x0 + 1, y, &c1, &r1);
    const ptrdiff_t step =
        span > 1 ? (ptrdiff_t(r1 - r0) * canonical_w + (c1 - c0)) * band.channels : 0;
    const float* p = band.Pixel(c0, r0 - band_y0);
    const size_t row_start = (size_t(y) * out.width + x0) * channels;
    if (!gray && (half || !wide)) {  // 8-bit RGB (the common case) or half RGB, a row at a time
      const float* values = p;
      if (step != 3) {  // rotated or mirrored: the row's pixels gathered in file order first
        float* dst = row.data();
        for (int x = 0; x < span; ++x, p += step, dst += 3) {
          dst[0] = p[0];
          dst[1] = p[1];
          dst[2] = p[2];
        }
        values = row.data();
      }
      if (half) {
        HalfBits(values, u16 + row_start, size_t(span) * 3, true);
      } else {
        QuantizeSrgb8(values, u8 + row_start, size_t(span) * 3, true);
      }
      continue;
    }
    size_t o_index = row_start;
    for (int x = 0; x < span; ++x, p += step) {
      float v[3] = {p[0], p[1], p[2]};
      if (gray) v[0] = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
      for (int k = 0; k < channels; ++k, ++o_index) {
        if (half) {
          u16[o_index] = Imath::half(std::max(0.0f, v[k])).bits();
        } else if (wide) {
          u16[o_index] = quantize(v[k]);
        } else {
          u8[o_index] = uint8_t(quantize(v[k]));
        }
      }
    }
  }
}

double DepthScaleMm(double max_abs_depth_mm) {
  return std::max(max_abs_depth_mm, 1e-3) / double(kDepthZeroCode - 1);
}

float DepthFromCode(uint16_t code, double scale_mm) {
  if (code == 0) return std::numeric_limits<float>::infinity();
  return float((int(code) - kDepthZeroCode) * scale_mm);
}

EncodedImage EncodeDepth(const ImageF& img, const Orientation& o, bool float32, double scale_mm) {
  EncodedImage out;
  EncodeDepthInto(img, o, float32, scale_mm, &out);
  return out;
}

void EncodeDepthInto(const ImageF& img, const Orientation& o, bool float32, double scale_mm,
                     EncodedImage* out_image) {
  const bool swap = o.rotate_deg == 90 || o.rotate_deg == 270;
  EncodedImage& out = *out_image;
  out.width = swap ? img.height : img.width;
  out.height = swap ? img.width : img.height;
  out.channels = 1;
  out.bit_depth = float32 ? 32 : 16;
  out.half_float = false;
  out.bytes.resize(size_t(out.width) * out.height * (out.bit_depth / 8));
  float* const f32 = reinterpret_cast<float*>(out.bytes.data());
  uint16_t* const u16 = reinterpret_cast<uint16_t*>(out.bytes.data());
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      int c, r;
      FileToCanonical(o, img.width, img.height, x, y, &c, &r);
      const float z = *img.Pixel(c, r);
      const size_t i = size_t(y) * out.width + x;
      if (float32) {
        f32[i] = z;
      } else if (!(z < std::numeric_limits<float>::infinity())) {
        u16[i] = 0;  // background (NaN cannot occur; it would read as background too)
      } else {
        const double code = std::round(double(z) / scale_mm) + kDepthZeroCode;
        u16[i] = uint16_t(std::clamp(code, 1.0, 65535.0));
      }
    }
  }
}

}  // namespace hogel
