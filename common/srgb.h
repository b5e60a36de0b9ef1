// The sRGB transfer functions on [0, 1] (IEC 61966-2-1): what the printed files store and what
// every accuracy measure compares, so shared by the encoder (formats/), the viewer model
// (pipeline/viewer_model.h) and the preview.
#pragma once

#include <algorithm>
#include <cmath>

namespace hogel {

inline float LinearToSrgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

inline float SrgbToLinear(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

// A linear value as a file with `levels` sRGB codes per channel stores it (255, 65535), decoded
// back to linear; `levels` 0 (linear half floats) leaves it as it is.
inline float QuantizeLikeFiles(float v, int levels) {
  if (levels <= 0) return v;
  return SrgbToLinear(std::round(LinearToSrgb(std::clamp(v, 0.0f, 1.0f)) * float(levels)) /
                      float(levels));
}

}  // namespace hogel
