// The value of an adaptive-DPP leaf at the directions it covers: affine in the direction.
//
// A leaf (pipeline/adaptive_dpp.h) is one traced sample of a coarse triangle that stands for the
// finest directions [first, end) under it. It holds its value at its first direction, `value` (C
// floats), and per channel c a gradient g_c (a 3-vector, 3 floats, in the coordinates of the
// directions); at direction d its value is
//
//   value[c] + g_c . (d - d_first)
//
// with d and d_first the directions' float xyz as the direction table stores them. A leaf of one
// direction, or one without a gradient (nullptr), is constant. The sampler that makes the leaves
// and every reader of kept light fields fill them with this one function, so a light field
// rebuilt from its file is the sampler's to the bit.
#pragma once

#include <cstddef>

namespace hogel {

// Writes C floats per direction d in [first, end) to out[d * C ...]; `xyz` holds 3 floats per
// direction of the table.
inline void FillLeaf(const float* value, const float* gradient, int channels, const float* xyz,
                     size_t first, size_t end, float* out) {
  const float* x0 = xyz + first * 3;
  for (size_t d = first; d < end; ++d) {
    const float* x = xyz + d * 3;
    const float dx = x[0] - x0[0], dy = x[1] - x0[1], dz = x[2] - x0[2];
    for (int c = 0; c < channels; ++c) {
      float v = value[c];
      if (gradient) {
        const float* g = gradient + c * 3;
        v += g[0] * dx + g[1] * dy + g[2] * dz;
      }
      out[d * size_t(channels) + size_t(c)] = v;
    }
  }
}

}  // namespace hogel
