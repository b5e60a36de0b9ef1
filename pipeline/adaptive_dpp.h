// Adaptive DPP: per hogel, the direction hierarchy traced coarse first and refined only where the
// light field changes.
//
// The hierarchy is the direction set's own (pipeline/direction_set.h): the children of triangle t
// are 4t .. 4t+3. Of the job's selection (the finest samples its DPP table needs), the sampler
// keeps the ancestors at each level from the coarse level down to the finest. Per hogel:
//
//  1. every coarse ancestor is traced, at its own centroid (with supersampling, its own pencil);
//  2. level by level, a traced triangle is split into its (selected) children unless the light
//     field around it is affine in the direction to within the tolerance T: the plane through
//     its value fitted (least squares, in its tangent plane) to its neighbours (the selected
//     triangles of its level that share a corner with it; comparing only across edges misses a
//     silhouette that clips a corner between two centroids) predicts every neighbour to within
//     T, in every linear-RGB channel and, where depth is recorded, in depth relative to the scene
//     box's diagonal (a surface against background always splits). So smooth shading, a linear
//     ramp, stays coarse; an edge, a highlight or a texture detail splits. A ring too small to
//     test a plane (kMinFitRing, at the selection's edge) is compared as a constant. A neighbour
//     not traced at this level counts with the value the plane of the coarser triangle that covers
//     it predicts there. T = 0 splits every triangle, so the finest level is traced in full, in the
//     order and packets of uniform DPP: the same pixels.
//  3. the triangles not split are the hogel's leaves, each with its fitted plane
//     (common/leaf_model.h): every finest sample under a leaf takes the plane's value at its
//     direction, and the job's table gathers the printer image from those as in uniform DPP.
//     The plane is continuous inside a leaf; across leaf borders two planes meet with the
//     difference T bounds.
//
// Each level's traced triangles are packed in increasing index order, 16 lines a packet: the
// hierarchical order keeps siblings and neighbouring parents together, so a packet of refined
// samples is as coherent as uniform DPP's (measured on the finest level of the duck and the
// heavy mesh: tracing the refined samples in the uniform packets that contain them took about as
// long, for 9-18% more lines). What a refined line costs more than the average uniform line is
// that it hits the surface: the lines uniform DPP traces in empty corners of the scene box are
// the cheap ones.
//
// Deterministic: a hogel's result depends only on the hogel, not on threads or order. Limit: a
// feature smaller than the coarse spacing that no coarse sample meets is not seen; min_level
// bounds that spacing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "common/geodesic.h"
#include "pipeline/direction_set.h"
#include "pipeline/method_options.h"
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"

namespace hogel {

// What adaptive sampling did, per hogel and summed.
struct AdaptiveCounts {
  int64_t hogels = 0;
  int64_t traced_min = 0, traced_max = 0;  // samples traced per hogel (before supersampling)
  int64_t leaves = 0;                      // leaves, all hogels
  std::array<int64_t, kMaxDppLevel + 1> traced_by_level{};  // samples traced at each level
  void Add(const AdaptiveCounts& o);
};

// One hogel's leaves, in the order of the table's samples they cover: leaf i covers samples
// [starts[i], starts[i+1]) (the last up to the end); `levels` its hierarchy level; `rgb` 3 floats
// each, its value at its first sample; `gradients` 9 floats (common/leaf_model.h) for each leaf
// that covers two samples or more, in leaf order.
struct SampleLeaves {
  std::vector<uint32_t> starts;
  std::vector<uint8_t> levels;
  std::vector<float> rgb;
  std::vector<float> gradients;
};

// The distinct ancestors `up` levels above `selected` (increasing triangle indices) into
// `ancestors`, increasing; returns, per ancestor, the index of the first selected triangle it
// covers, and the selection's size at the end.
std::vector<uint32_t> SelectionAncestors(const std::vector<int64_t>& selected, int up,
                                         std::vector<int64_t>* ancestors);

class AdaptiveSampler {
 public:
  // `selected`: the finest samples (triangle indices of `set`'s leaves, increasing), in the
  // table's order. `coarse_steps`: levels between the coarse level and the leaves, at most
  // set.Levels(). `depth_scale`: the length (mm) depth differences are relative to.
  AdaptiveSampler(const DirectionSet& set, const std::vector<int64_t>& selected, int coarse_steps,
                  double tolerance, int supersample, double depth_scale);

  struct Scratch {
    std::vector<std::vector<float>> rgb, depth;  // per level, per triangle
    std::vector<std::vector<float>> slope;       // per level, kSlope floats per triangle
    std::vector<std::vector<uint8_t>> split;     // per level, per triangle
    std::vector<std::vector<uint32_t>> active;   // per level, the triangles traced
  };
  // Traces the hogel at `p`: `samples` gets 3 floats per selected sample and, with `depth`, each
  // its depth; `leaves` the hogel's leaves.
  void Trace(const RayScene& scene, const glm::dvec3& p, Scratch* s, std::vector<float>* samples,
             std::vector<float>* depth, SampleLeaves* leaves, TraceCounters* trace,
             AdaptiveCounts* counts) const;

 private:
  // Hierarchy level of step j (0 = coarse).
  int LevelOf(int step) const { return first_level_ + step; }
  // A triangle's fitted plane's slope: for the 4 channels (r, g, b, depth), the x components,
  // then the y, then the z.
  static constexpr size_t kSlope = 12;
  // The fewest neighbours a plane is fitted to: a full ring has 12 (10 at the icosahedron's
  // vertices), one at the edge of the selection 2 to 7.
  static constexpr uint32_t kMinFitRing = 8;
  static constexpr uint32_t kMaxRing = 32;  // more than any triangle has

  struct Level {
    std::vector<int64_t> triangles;      // increasing
    std::vector<uint32_t> first;         // first selected sample covered; + end sentinel
    std::vector<uint32_t> child_begin;   // into the next level; + end sentinel
    std::vector<uint32_t> parent;        // into the previous level
    std::vector<uint32_t> ring_offsets;  // above the leaves: triangle i's neighbours are
    std::vector<uint32_t> ring;          // ring[ring_offsets[i] .. ring_offsets[i+1])
    std::vector<glm::vec3> fit;          // per ring entry: its weight in the plane's slope
    std::vector<glm::vec3> offsets;      // per ring entry: its centre less the triangle's
    std::vector<glm::vec3> centres;      // per triangle, its sample direction
    std::vector<glm::vec3> directions;   // n^2 per triangle
  };
  void BuildRings(const DirectionSet& set, int step);
  void TraceActive(const RayScene& scene, const glm::dvec3& p, int step, Scratch* s, bool depth,
                   TraceCounters* trace) const;
  void Predict(int step, Scratch* s, bool depth) const;
  bool Split(int step, uint32_t i, Scratch* s, bool depth) const;
  bool SplitWithSlope(const Level& L, uint32_t i, const float* rgb, const float* dep, bool depth,
                      float* slope) const;
  void EmitLeaves(Scratch* s, int step, uint32_t i, bool depth, SampleLeaves* leaves) const;

  int steps_, first_level_, n2_;
  double tolerance_, depth_scale_;
  std::vector<Level> levels_;  // step 0 (coarse) .. steps_ (the selection)
};

}  // namespace hogel
