// Adaptive DPP: per hogel, the direction hierarchy traced coarse first and refined only where the
// light field changes.
//
// The hierarchy is the direction set's own (pipeline/direction_set.h): the children of triangle t
// are 4t .. 4t+3. Of the job's selection (the finest samples its DPP table needs), the sampler
// keeps the ancestors at each level from the coarse level down to the finest. Per hogel:
//
//  1. every coarse ancestor is traced, at its own centroid (with supersampling, its own pencil);
//  2. level by level, a traced triangle is split into its (selected) children unless it differs
//     by less than the tolerance T from each of its neighbours (the selected triangles of its
//     level that share a corner with it; comparing only across edges misses a silhouette that
//     clips a corner between two centroids): in every linear-RGB
//     channel, and, where depth is recorded, in depth relative to the scene box's diagonal (a
//     surface against background always differs). A neighbour not traced at this level counts with
//     the value of the coarser triangle that covers it. T = 0 splits every triangle, so the finest
//     level is traced in full, in the order and packets of uniform DPP: byte-identical output.
//  3. the triangles not split are the hogel's leaves. Every finest sample takes the value of the
//     leaf that covers it, and the job's table gathers the printer image from those as in uniform
//     DPP. Rule at level boundaries: a leaf is constant over its triangle; the linear kernel blends
//     across leaf borders as across any two samples, so the result is continuous wherever the
//     kernel is.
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
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"
#include "pipeline/method_options.h"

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
// [starts[i], starts[i+1]) (the last up to the end); `levels` its hierarchy level, 3 floats each.
struct SampleLeaves {
  std::vector<uint32_t> starts;
  std::vector<uint8_t> levels;
  std::vector<float> rgb;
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

  struct Level {
    std::vector<int64_t> triangles;      // increasing
    std::vector<uint32_t> first;         // first selected sample covered; + end sentinel
    std::vector<uint32_t> child_begin;   // into the next level; + end sentinel
    std::vector<uint32_t> parent;        // into the previous level
    std::vector<uint32_t> ring_offsets;  // above the leaves: triangle i's neighbours are
    std::vector<uint32_t> ring;          // ring[ring_offsets[i] .. ring_offsets[i+1])
    std::vector<glm::vec3> directions;   // n^2 per triangle
  };
  void TraceActive(const RayScene& scene, const glm::dvec3& p, int step, Scratch* s, bool depth,
                   TraceCounters* trace) const;
  bool Differs(const Scratch& s, int step, uint32_t a, uint32_t b, bool depth) const;
  void EmitLeaves(const Scratch& s, int step, uint32_t i, SampleLeaves* leaves) const;

  int steps_, first_level_, n2_;
  double tolerance_, depth_scale_;
  std::vector<Level> levels_;  // step 0 (coarse) .. steps_ (the selection)
};

}  // namespace hogel
