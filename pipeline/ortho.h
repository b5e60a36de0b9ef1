// Direction-orthogonal planes (seed section 6.2.4, Table 6.2): instead of a pinhole view from every
// hogel, one orthographic image per direction d on a plane orthogonal to d, with samples of the
// hogel pitch (times a factor). The plate's projection shrinks by cos(theta) = d.z, so glancing
// directions need fewer samples. The radiance of (hogel p, d) is read from d's image at p's
// projection (bilinear, or nearest).
//
// The lattice of direction d: u = the projection of +x onto the plane (normalised), v = d x u, so
// hogel rows project onto lattice rows; spacing s = pitch * factor; origin = the projection of
// hogel (0, 0). Every lattice sample is one line (through c00 + m s u + n s v, direction d), the
// same whatever the tiling, so results do not depend on how the hologram is cut. For d = +z with
// factor 1 the lattice is the hogel grid itself and the lines are exactly the per-hogel ones.
//
// Transpose in bounded memory: the output is per hogel, the rendering per direction. The hologram
// is cut into hogel tiles whose light field (hogels x directions x 3 floats) fits the memory
// budget; each tile traces the part of every direction's lattice that its hogels need (its
// footprint plus the one-cell reconstruction margin), then resamples and writes its hogels. Tiles
// re-trace the lattice samples they share with neighbours (counted in the stats) instead of
// spilling a hundreds-of-gigabytes light field to disk; peak memory is the tile buffer.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/image.h"
#include "common/progress.h"
#include "common/stats.h"
#include "pipeline/method.h"
#include "pipeline/render.h"
#include "printers/geometry.h"

namespace hogel {

struct OrthoOptions {
  double spacing_factor = 1.0;                     // lattice spacing in hogel pitches
  bool nearest = false;                            // nearest lattice sample instead of bilinear
  int64_t memory_budget_bytes = int64_t(1) << 30;  // bound on the tile's light-field buffer
};

class OrthoLattice {
 public:
  OrthoLattice(const glm::dvec3& d, const HogelGrid& grid, double spacing_mm);
  // Lattice coordinates (alpha, beta) of hogel (col, row)'s projection.
  glm::dvec2 HogelCoords(int col, int row) const {
    return {col * a_col_ + row * a_row_, col * b_col_ + row * b_row_};
  }
  // A point on the line of lattice sample (m, n).
  glm::dvec3 Point(int64_t m, int64_t n) const {
    return origin_ + double(m) * su_ + double(n) * sv_;
  }

  // Lattice row n needs samples m0..m1 (inclusive; none when m0 > m1).
  // Samples m0..m1 (inclusive) of lattice row n; empty when m0 > m1 (an empty row may hold
  // INT64_MAX and INT64_MIN, so never subtract without Count()).
  struct Span {
    int64_t n, m0, m1;
    int64_t Count() const { return m0 > m1 ? 0 : m1 - m0 + 1; }
  };
  // The samples needed to reconstruct every hogel of `rect`: consecutive rows n by increasing n.
  std::vector<Span> Needed(const HogelRect& rect, bool nearest) const;

 private:
  glm::dvec3 origin_, su_, sv_;
  double a_col_, a_row_, b_col_, b_row_;
};

// Lattice samples needed for `rect` over all `dirs` (no tracing): for the stats and the saving.
int64_t CountOrthoSamples(const std::vector<glm::dvec3>& dirs, const HogelGrid& grid,
                          const HogelRect& rect, const OrthoOptions& options);
// Seed Table 6.2: 1 - mean cos(theta) over the directions.
double PredictedPositionalSaving(const std::vector<glm::dvec3>& dirs);
// The saving measured is MeasuredPositionalSaving (common/stats.h).

// Traces the light field of the hogels of `tile` for `dirs`: (*out)[(h * D + k) * 3 ...] for hogel
// h = (row - tile.row0) * width + (col - tile.col0) and direction k. Parallel over directions.
// Returns the number of lattice samples set up (traced or culled).
// `progress`, if given, advances by the tile's hogel count per direction traced.
int64_t TraceOrthoTile(const RayScene& scene, const HogelGrid& grid, const HogelRect& tile,
                       const std::vector<glm::dvec3>& dirs, const OrthoOptions& options,
                       std::vector<float>* out, TraceCounters* counters,
                       Progress* progress = nullptr);

struct OrthoTotals {
  RenderTotals render;
  int64_t lattice_samples = 0;    // orthographic samples set up (traced + culled)
  int64_t per_hogel_samples = 0;  // hogels x directions: what per-hogel planes would trace
  int64_t tiles = 0;
  int tile_w = 0, tile_h = 0;
  int64_t tile_buffer_bytes = 0;
  // Adds another batch's: counts add, the tile sizes and buffer are the largest.
  OrthoTotals& operator+=(const OrthoTotals& o) {
    render += o.render;
    lattice_samples += o.lattice_samples;
    per_hogel_samples += o.per_hogel_samples;
    tiles += o.tiles;
    tile_w = std::max(tile_w, o.tile_w);
    tile_h = std::max(tile_h, o.tile_h);
    tile_buffer_bytes = std::max(tile_buffer_bytes, o.tile_buffer_bytes);
    return *this;
  }
};

// Hogels per tile under the budget for `directions` samples per hogel; throws
// std::invalid_argument when the budget cannot hold one hogel's light field.
int64_t OrthoTileHogels(size_t directions, const OrthoOptions& options);

// The ortho counterpart of RenderHogels: renders `hogels` (within `rect`) tile by tile through
// `method` (SampleDirections / FinishHogel) into `sink`. Progress counts in units of
// hogel x direction (tracing a tile's direction, then finishing each hogel, each count as half of
// the hogel's 2 x D units), displayed as hogels. Throws std::invalid_argument when the
// budget cannot hold one hogel's light field.
OrthoTotals RenderHogelsOrthogonal(Method& method, const RayScene& scene, const HogelGrid& grid,
                                   const HogelRect& rect, const std::vector<HogelIndex>& hogels,
                                   const OrthoOptions& options, HogelSink* sink,
                                   Progress* progress);

}  // namespace hogel
