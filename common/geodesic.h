// The limits of DPP's geodesic direction sets (pipeline/direction_set.h), for code that must not
// depend on the pipeline (the light-field file format): frequencies 1 .. kMaxDppFrequency, the
// seed's levels L = log2(frequency) 0 .. kMaxDppLevel, 20 n^2 triangles at frequency n.
#pragma once

#include <cstdint>

namespace hogel {

inline constexpr int kMaxDppLevel = 9;
inline constexpr int kMaxDppFrequency = 1 << kMaxDppLevel;

// log2(n) when n is a power of two (the seed's level), else -1.
constexpr int DppLevelOf(int frequency) {
  if (frequency < 1 || (frequency & (frequency - 1)) != 0) return -1;
  int level = 0;
  while ((1 << level) < frequency) ++level;
  return level;
}

constexpr int64_t DppTriangleCount(int frequency) {
  return int64_t(20) * frequency * frequency;
}

}  // namespace hogel
