// DPP resampling: from the isotropic direction samples of a hogel to the printer's planar window.
//
// For every printer pixel (its centre direction d) the table holds sample indices and weights; the
// same table serves every hogel, so applying it is a memory-bound gather. Kernels:
//
//  * constant: the sample whose triangle (pencil) contains d, weight 1.
//  * linear: spherical barycentric interpolation over a triangulation of the samples. Sample
//    centroids do not form triangles of their own, so each leaf triangle T (centroid c_T) is cut
//    along c_T-to-corner arcs into three parts, one per edge; the part at edge (u, v), shared with
//    neighbour N, is split by the arc c_T-c_N into the triangles (c_T, c_N, u) and (c_T, c_N, v).
//    The value at a vertex w is the mean of the samples of the 5 or 6 triangles around it. d gets
//    gnomonic barycentric weights (l_T, l_N, l_w) in its triangle; l_w is shared equally by the
//    ring of w. Weights are non-negative and sum to 1; along every arc between two such triangles
//    both sides use the same two values, so the interpolant is continuous; at a centroid it
//    reproduces that sample exactly.
//
// The selection is the set of samples that the table references ("window": exactly what the kernel
// needs) or every sample within a cone around +z ("cone"), which must contain the former.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/large_alloc.h"
#include "pipeline/cached_tables.h"
#include "pipeline/direction_set.h"
#include "printers/geometry.h"
#include "pipeline/method_options.h"

namespace hogel {


struct DppTable {
  int frequency = 1;               // of the direction set (pipeline/direction_set.h)
  std::vector<int64_t> triangles;  // the selected samples' triangle indices, increasing (the
                                   // hierarchical, space-filling order used for tracing)
  // Vertex values (linear kernel): vertex v is the mean of samples
  // ring_members[ring_offsets[v] .. ring_offsets[v+1]) (indices into `triangles`).
  std::vector<uint32_t> ring_offsets{0};
  std::vector<uint32_t> ring_members;
  // Per printer pixel, taps_per_pixel (index, weight) pairs; an index < D is a sample, D + v is
  // vertex v. Weights are >= 0 and sum to 1 per pixel.
  int taps_per_pixel = 1;
  LargeVector<uint32_t> taps;  // (large: on huge pages, common/large_alloc.h)
  LargeVector<float> weights;
  int64_t inside_window = 0;       // selected samples whose direction lies inside the window
  int64_t margin = 0;              // selected samples outside it (needed by the kernel or cone)
  double cone_half_angle_deg = 0;  // cone selections: the half-angle used
  double build_seconds = 0;

  int64_t Directions() const { return int64_t(triangles.size()); }
  int64_t Vertices() const { return int64_t(ring_offsets.size()) - 1; }
  size_t Bytes() const {
    return (ring_offsets.size() + ring_members.size() + taps.size() + weights.size()) * 4 +
           triangles.size() * 8;
  }
  // Pixel i's weights expanded to samples only (vertex shares spread over their rings), by
  // increasing sample index: what the gather computes, for tests and tools.
  std::vector<std::pair<uint32_t, double>> SampleWeights(size_t pixel) const;
  // The sample whose pencil holds printer pixel i's direction (the first tap of either kernel).
  uint32_t Containing(size_t pixel) const { return taps[pixel * taps_per_pixel]; }
  // The samples pixel i's value depends on (taps of non-zero weight, vertices expanded to their
  // rings), appended to `out`.
  void SamplesOf(size_t pixel, std::vector<uint32_t>* out) const;
  // Applies the table: `samples` holds 3 floats per direction; `vertices` is scratch; `out` gets
  // 3 floats per printer pixel. Thread-safe.
  void Gather(const float* samples, std::vector<float>* vertices, float* out, size_t pixels) const;
  // Gather in two steps, for callers that take the pixels a band at a time: PrepareGather fills
  // `vertices` from the samples, then GatherPixels writes pixels [first, first + count) to `out`.
  void PrepareGather(const float* samples, std::vector<float>* vertices) const;
  void GatherPixels(const std::vector<float>& vertices, size_t first, size_t count,
                    float* out) const;
};

// Builds the table for the printer window. `cone_half_angle_deg` is used for cone selections;
// 0 picks the smallest cone that holds every sample the window needs. Throws std::invalid_argument
// (with the numbers) when a given cone is too narrow for the window.
DppTable BuildDppTable(const DirectionSet& set, const Window& printer, DppKernel kernel,
                       DppSelection selection, double cone_half_angle_deg);

// What determines a table, as text (the frequency, the printer window to the bit, the kernel, the
// selection and the requested cone), with kDppTableVersion: the key a cached table is kept under.
// Bump kDppTableVersion whenever BuildDppTable can give another table for the same inputs, so that
// tables kept by earlier builds are rebuilt rather than used (tests pin a table's checksum).
inline constexpr int kDppTableVersion = 1;
std::string DppTableKey(int frequency, const Window& printer, DppKernel kernel,
                        DppSelection selection, double cone_half_angle_deg);
// The table as bytes (everything but build_seconds), and back. DecodeDppTable checks that the
// bytes describe a usable table for `frequency`, `pixels` printer pixels and `kernel` — sizes,
// increasing samples, indices in range, weights >= 0 summing to 1 per pixel — and throws
// InputError(`path`, what is wrong) otherwise, so a table read from disk can never index out of
// range.
LargeVector<char> EncodeDppTable(const DppTable& table);
DppTable DecodeDppTable(std::string_view bytes, const std::string& path, int frequency,
                        size_t pixels, DppKernel kernel);
// Why `table` is not what BuildDppTable gives for (set, printer, kernel) at `count` pixels drawn
// with `seed` — a different sample, vertex ring, or a weight off by more than 1e-6 — or "".
std::string SampledEntriesProblem(const DppTable& table, const DirectionSet& set,
                                  const Window& printer, DppKernel kernel, int count,
                                  uint64_t seed);
// The pixels of a cached table re-derived before it is used.
inline constexpr int kCheckedPixels = 256;
// BuildDppTable through `cache` (may be null): the table it holds for this configuration when that
// decodes and kCheckedPixels of its pixels, drawn at random, re-derive to its entries; else built
// and offered to it (Keep). `source` says which; the table is the same. What this guards against:
// a cache file that is intact by its checksum and structure but holds another table — one of
// another configuration or build relabelled, corrupted and re-summed, or forged. A table wrong in
// a share p of its pixels passes one run's check with probability (1 - p)^256 (p = 1%: 7.6%;
// p = 5%: 2e-6), and a table wrong in only a handful of pixels can pass; deleting cache/ is always
// safe.
DppTable FindOrBuildDppTable(const DirectionSet& set, const Window& printer, DppKernel kernel,
                             DppSelection selection, double cone_half_angle_deg, TableCache* cache,
                             TableSource* source);

// The kernel's weights for one direction, by triangle index (what a table row holds, expanded):
// for probing directions on vertices, edges and poles.
std::vector<std::pair<int64_t, double>> DppWeightsAt(const DirectionSet& set, const glm::dvec3& d,
                                                     DppKernel kernel);

// Exact solid angle (sr) of the window-coordinate rectangle [x0, x1] x [y0, y1] at distance 1.
double RectangleSolidAngle(double x0, double x1, double y0, double y1);
// The largest solid angle of a pixel of an M x N window (the pixel at the centre).
double MaxPixelSolidAngle(const Window& window);
// Solid angle of the printer window: the seed's 2 fovx sin(fovy/2) (a latitude-longitude
// rectangle; 2 fov sin(fov/2) for a square window) and the exact planar-window value
// 4 asin(sin a sin b), with a, b the half-angles.
double SeedWindowSolidAngle(double fov_x_deg, double fov_y_deg);
double ExactWindowSolidAngle(double fov_x_deg, double fov_y_deg);
// Seed Table 6.1: D / N^2 = window solid angle / window area in window coordinates (4 tan a tan b).
double PredictedDppRatio(double window_solid_angle, double fov_x_deg, double fov_y_deg);

// The seed's rule, at any frequency: the smallest frequency whose largest sample solid angle does
// not exceed the largest solid angle of a pixel of `window`; -1 if even kMaxFrequency is coarser.
int MatchFrequency(const Window& window);
// The seed's own rule, over its levels only (n = 2^L, so D steps by 4x): the smallest level, or -1.
int MatchLevel(const Window& window);

// n x n supersampling of a sample's pencil: n^2 directions at the centroids of the n^2 equal flat
// sub-triangles of its triangle, projected onto the sphere. n = 1 gives the sample itself.
// `level`: of a coarser hierarchy level (pipeline/direction_set.h), triangle `triangle` of that
// level, whose sample is its normalised centroid; default the leaves.
std::vector<glm::dvec3> PencilDirections(const DirectionSet& set, int64_t triangle, int n,
                                         int level = -1);

}  // namespace hogel
