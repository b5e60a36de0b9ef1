#include "pipeline/adaptive_dpp.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "common/parallel.h"
#include "pipeline/dpp_table.h"

namespace hogel {

std::vector<uint32_t> SelectionAncestors(const std::vector<int64_t>& selected, int up,
                                         std::vector<int64_t>* ancestors) {
  // Ancestors of increasing triangles increase, so repeats are neighbours and each ancestor
  // covers a contiguous run of the selection.
  ancestors->clear();
  std::vector<uint32_t> first;
  for (uint32_t i = 0; i < uint32_t(selected.size()); ++i) {
    const int64_t t = selected[i] >> (2 * up);
    if (ancestors->empty() || ancestors->back() != t) {
      ancestors->push_back(t);
      first.push_back(i);
    }
  }
  first.push_back(uint32_t(selected.size()));
  return first;
}

void AdaptiveCounts::Add(const AdaptiveCounts& o) {
  if (o.hogels == 0) return;
  traced_min = hogels == 0 ? o.traced_min : std::min(traced_min, o.traced_min);
  traced_max = std::max(traced_max, o.traced_max);
  hogels += o.hogels;
  leaves += o.leaves;
  for (size_t l = 0; l < traced_by_level.size(); ++l) traced_by_level[l] += o.traced_by_level[l];
}

AdaptiveSampler::AdaptiveSampler(const DirectionSet& set, const std::vector<int64_t>& selected,
                                 int coarse_steps, double tolerance, int supersample,
                                 double depth_scale)
    : steps_(coarse_steps),
      first_level_(set.Levels() - coarse_steps),
      n2_(std::max(1, supersample) * std::max(1, supersample)),
      tolerance_(tolerance),
      depth_scale_(depth_scale > 0 ? depth_scale : 1.0),
      levels_(size_t(coarse_steps) + 1) {
  if (coarse_steps < 0 || coarse_steps > set.Levels()) {
    throw std::invalid_argument("adaptive DPP: " + std::to_string(coarse_steps) +
                                " levels of refinement, but the direction set has " +
                                std::to_string(set.Levels()) + " below its grid");
  }
  if (selected.empty() || selected.size() >= (size_t(1) << 31)) {
    throw std::invalid_argument("adaptive DPP: " + std::to_string(selected.size()) +
                                " samples selected");
  }
  for (int j = 0; j <= steps_; ++j) {
    Level& L = levels_[size_t(j)];
    L.first = SelectionAncestors(selected, steps_ - j, &L.triangles);
  }
  for (int j = 0; j < steps_; ++j) {
    Level& L = levels_[size_t(j)];
    Level& next = levels_[size_t(j) + 1];
    next.parent.resize(next.triangles.size());
    L.child_begin.assign(L.triangles.size() + 1, uint32_t(next.triangles.size()));
    for (uint32_t c = uint32_t(next.triangles.size()); c-- > 0;) {
      const int64_t parent = next.triangles[c] >> 2;
      const auto at = std::lower_bound(L.triangles.begin(), L.triangles.end(), parent);
      const uint32_t pi = uint32_t(at - L.triangles.begin());
      next.parent[c] = pi;
      L.child_begin[pi] = c;
    }
  }
  // Directions: each triangle's pencil.
  for (int j = 0; j <= steps_; ++j) {
    Level& L = levels_[size_t(j)];
    const int level = LevelOf(j);
    L.directions.resize(L.triangles.size() * size_t(n2_));
    ParallelFor(L.triangles.size(), 256, [&](size_t begin, size_t end, int) {
      for (size_t i = begin; i < end; ++i) {
        const std::vector<glm::dvec3> pencil =
            PencilDirections(set, L.triangles[i], supersample, level);
        for (size_t k = 0; k < pencil.size(); ++k)
          L.directions[i * size_t(n2_) + k] = glm::vec3(pencil[k]);
      }
    });
  }
  // Neighbours above the leaves: the selected triangles of the same level that share a corner
  // with it (its 1-ring: 12 where six triangles meet at each corner). Corners shared by several
  // triangles are bitwise the same in all of them (pipeline/direction_set.h), so they are matched
  // by their bits.
  struct Bits {
    size_t operator()(const std::array<uint64_t, 3>& k) const {
      return size_t((k[0] * 0x9E3779B97F4A7C15ull) ^ (k[1] * 0xC2B2AE3D27D4EB4Full) ^
                    (k[2] * 0x165667B19E3779F9ull));
    }
  };
  for (int j = 0; j < steps_; ++j) {
    Level& L = levels_[size_t(j)];
    const size_t count = L.triangles.size();
    std::vector<std::array<std::array<uint64_t, 3>, 3>> corners(count);
    ParallelFor(count, 256, [&](size_t begin, size_t end, int) {
      for (size_t i = begin; i < end; ++i) {
        const auto c = set.Corners(L.triangles[i], LevelOf(j));
        for (size_t v = 0; v < 3; ++v) {
          for (int a = 0; a < 3; ++a) std::memcpy(&corners[i][v][size_t(a)], &c[v][a], 8);
        }
      }
    });
    std::unordered_map<std::array<uint64_t, 3>, std::vector<uint32_t>, Bits> around;
    for (uint32_t i = 0; i < uint32_t(count); ++i)
      for (const auto& key : corners[i]) around[key].push_back(i);
    L.ring_offsets.assign(1, 0);
    std::vector<uint32_t> ring;
    for (uint32_t i = 0; i < uint32_t(count); ++i) {
      ring.clear();
      for (const auto& key : corners[i])
        for (uint32_t k : around[key])
          if (k != i) ring.push_back(k);
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      L.ring.insert(L.ring.end(), ring.begin(), ring.end());
      L.ring_offsets.push_back(uint32_t(L.ring.size()));
    }
  }
}

void AdaptiveSampler::TraceActive(const RayScene& scene, const glm::dvec3& p, int step, Scratch* s,
                                  bool depth, TraceCounters* trace) const {
  const Level& L = levels_[size_t(step)];
  const std::vector<uint32_t>& active = s->active[size_t(step)];
  float* rgb = s->rgb[size_t(step)].data();
  float* dep = s->depth[size_t(step)].data();
  for (uint32_t i : active) {
    rgb[i * 3] = rgb[i * 3 + 1] = rgb[i * 3 + 2] = 0.0f;
    if (depth) dep[i] = kBackgroundDepth;
  }
  // Lines in packets of 16, triangle by triangle and each triangle's sub-directions in order, as
  // uniform DPP packs them.
  const float weight = 1.0f / float(n2_);
  const size_t lines = active.size() * size_t(n2_);
  LaneDirs dirs;
  float* outs[16];
  float* depth_outs[16];
  for (size_t base = 0; base < lines; base += 16) {
    const int lanes = int(std::min<size_t>(16, lines - base));
    for (int k = 0; k < lanes; ++k) {
      const size_t line = base + size_t(k);
      const uint32_t i = active[line / size_t(n2_)];
      dirs.Set(k, L.directions[size_t(i) * size_t(n2_) + line % size_t(n2_)]);
      outs[k] = rgb + size_t(i) * 3;
      if (depth) depth_outs[k] = dep + i;
    }
    for (int k = lanes; k < 16; ++k) dirs.Set(k, glm::vec3(0, 0, 1));
    TracePacket(scene, p, dirs, lanes, weight, outs, trace, depth ? depth_outs : nullptr);
  }
}

bool AdaptiveSampler::Differs(const Scratch& s, int step, uint32_t a, uint32_t b,
                              bool depth) const {
  const float* rgb = s.rgb[size_t(step)].data();
  for (int c = 0; c < 3; ++c) {
    if (!(std::abs(double(rgb[a * 3 + c]) - double(rgb[b * 3 + c])) < tolerance_)) return true;
  }
  if (!depth) return false;
  const float da = s.depth[size_t(step)][a], db = s.depth[size_t(step)][b];
  if (da == kBackgroundDepth || db == kBackgroundDepth) return da != db;
  return !(std::abs(double(da) - double(db)) < tolerance_ * depth_scale_);
}

void AdaptiveSampler::EmitLeaves(const Scratch& s, int step, uint32_t i,
                                 SampleLeaves* leaves) const {
  const Level& L = levels_[size_t(step)];
  if (step < steps_ && s.split[size_t(step)][i]) {
    for (uint32_t c = L.child_begin[i]; c < L.child_begin[i + 1]; ++c)
      EmitLeaves(s, step + 1, c, leaves);
    return;
  }
  leaves->starts.push_back(L.first[i]);
  leaves->levels.push_back(uint8_t(LevelOf(step)));
  const float* v = &s.rgb[size_t(step)][size_t(i) * 3];
  leaves->rgb.insert(leaves->rgb.end(), v, v + 3);
}

void AdaptiveSampler::Trace(const RayScene& scene, const glm::dvec3& p, Scratch* s,
                            std::vector<float>* samples, std::vector<float>* depth,
                            SampleLeaves* leaves, TraceCounters* trace,
                            AdaptiveCounts* counts) const {
  const size_t steps = size_t(steps_) + 1;
  s->rgb.resize(steps);
  s->depth.resize(steps);
  s->split.resize(steps);
  s->active.resize(steps);
  const bool with_depth = depth != nullptr;
  AdaptiveCounts mine;
  mine.hogels = 1;
  int64_t traced = 0;
  for (int j = 0; j <= steps_; ++j) {
    const Level& L = levels_[size_t(j)];
    const size_t count = L.triangles.size();
    std::vector<float>& rgb = s->rgb[size_t(j)];
    std::vector<float>& dep = s->depth[size_t(j)];
    std::vector<uint32_t>& active = s->active[size_t(j)];
    rgb.resize(count * 3);
    if (with_depth) dep.resize(count);
    active.clear();
    if (j == 0) {
      for (uint32_t i = 0; i < uint32_t(count); ++i) active.push_back(i);
    } else {
      // Every triangle starts with its parent's value; the children of split parents are traced.
      const Level& up = levels_[size_t(j) - 1];
      const std::vector<float>& up_rgb = s->rgb[size_t(j) - 1];
      for (uint32_t i = 0; i < uint32_t(count); ++i) {
        const uint32_t q = L.parent[i];
        std::copy_n(&up_rgb[size_t(q) * 3], 3, &rgb[size_t(i) * 3]);
        if (with_depth) dep[i] = s->depth[size_t(j) - 1][q];
      }
      for (uint32_t q : s->active[size_t(j) - 1]) {
        if (!s->split[size_t(j) - 1][q]) continue;
        for (uint32_t c = up.child_begin[q]; c < up.child_begin[q + 1]; ++c) active.push_back(c);
      }
    }
    TraceActive(scene, p, j, s, with_depth, trace);
    mine.traced_by_level[size_t(LevelOf(j))] += int64_t(active.size());
    traced += int64_t(active.size());
    if (j == steps_) break;
    std::vector<uint8_t>& split = s->split[size_t(j)];
    split.assign(count, 0);
    for (uint32_t i : active) {
      bool refine = !(tolerance_ > 0);
      for (uint32_t k = L.ring_offsets[i]; k < L.ring_offsets[i + 1] && !refine; ++k) {
        refine = Differs(*s, j, i, L.ring[k], with_depth);
      }
      split[i] = refine;
    }
  }
  mine.traced_min = mine.traced_max = traced;
  leaves->starts.clear();
  leaves->levels.clear();
  leaves->rgb.clear();
  for (uint32_t i = 0; i < uint32_t(levels_[0].triangles.size()); ++i) EmitLeaves(*s, 0, i, leaves);
  mine.leaves = int64_t(leaves->starts.size());
  // The finest level is the selection: handed over, not copied (the caller's buffers become this
  // scratch's for the next hogel, which overwrites them).
  samples->swap(s->rgb[size_t(steps_)]);
  if (depth) depth->swap(s->depth[size_t(steps_)]);
  counts->Add(mine);
}

}  // namespace hogel
