// The preview pyramid: reduced copies of every hogel image, written by `hogel run` beside the
// printer files as derived data, so that a preview of a large hologram can read a few kilobytes
// per hogel instead of its full file (preview/views.h says when a level is fine enough).
//
// Level f holds the canonical image (unoriented, W x H over the printer's window) reduced by f
// per axis: each pixel is the mean, in linear light, of an f x f block clipped to [0, 1] (each
// level is reduced from the one before it, the first from the hogel image), stored as 8-bit sRGB
// RGB in an LZW TIFF at pyramid/F/ROW/COL.tif (4-digit row and column). A level exists only when f
// divides both W and H, so its pixels cover the window exactly. Each file is listed in the
// manifest (kind "pyramid", under "pyramid.files") with its size and checksum like any output.
#pragma once

#include <string>
#include <vector>

#include "common/image.h"
#include "formats/output_layout.h"

namespace hogel {

// The reductions written, finest first; each divides the next.
inline constexpr int kPyramidFactors[] = {4, 16};

// The factors of kPyramidFactors a W x H canonical image gets (those dividing both sides).
std::vector<int> PyramidFactors(int width, int height);
// An RGB image reduced by `factor` per axis (box mean per channel of the values clamped to
// [0, 1], what an 8-bit file holds) into `out`, whose storage is reused. `factor` must divide
// both sides.
void ReduceImage(const ImageF& canonical, int factor, ImageF* out);
// The same for a band of rows [band_y0, band_y0 + band.height) of an image, into the rows of
// `out` (already sized to the reduced image) that it covers. `factor` must divide band_y0 and
// the band's sides.
void ReduceRows(const ImageF& band, int band_y0, int factor, ImageF* out);

}  // namespace hogel
