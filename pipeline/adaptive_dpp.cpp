#include "pipeline/adaptive_dpp.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "common/leaf_model.h"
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
  for (int j = 0; j <= steps_; ++j) {
    Level& L = levels_[size_t(j)];
    L.centres.resize(L.triangles.size());
    for (size_t i = 0; i < L.triangles.size(); ++i)
      L.centres[i] = glm::vec3(PencilDirections(set, L.triangles[i], 1, LevelOf(j))[0]);
  }
  for (int j = 0; j < steps_; ++j) BuildRings(set, j);
}

void AdaptiveSampler::BuildRings(const DirectionSet& set, int step) {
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
  Level& L = levels_[size_t(step)];
  const size_t count = L.triangles.size();
  std::vector<std::array<std::array<uint64_t, 3>, 3>> corners(count);
  ParallelFor(count, 256, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i) {
      const auto c = set.Corners(L.triangles[i], LevelOf(step));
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
    if (ring.size() > kMaxRing)
      throw std::logic_error("adaptive DPP: a triangle with " + std::to_string(ring.size()) +
                             " neighbours");
    L.ring.insert(L.ring.end(), ring.begin(), ring.end());
    L.ring_offsets.push_back(uint32_t(L.ring.size()));
    for (uint32_t k : ring) L.offsets.push_back(L.centres[k] - L.centres[i]);
  }
  // The plane's fit: in the tangent plane at the triangle's centre (basis e1, e2), the least-
  // squares slope through the centre's value is (A^T A)^-1 A^T dv, A the neighbours' offsets; so
  // neighbour k's weight is the vector e1 u_k + e2 v_k with (u_k, v_k) = (A^T A)^-1 a_k. A ring
  // too small to test a plane (at the edge of the selection, where two or three neighbours fit
  // any plane exactly) or too thin (its offsets on one line) gets no slope: the triangle is then
  // compared as a constant.
  L.fit.assign(L.ring.size(), glm::vec3(0.0f));
  ParallelFor(count, 256, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i) {
      if (L.ring_offsets[i + 1] - L.ring_offsets[i] < kMinFitRing) continue;
      const glm::dvec3 c(L.centres[i]);
      const glm::dvec3 e1 = glm::normalize(
          glm::cross(c, std::abs(c.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
      const glm::dvec3 e2 = glm::cross(c, e1);
      double m00 = 0, m01 = 0, m11 = 0;
      for (uint32_t k = L.ring_offsets[i]; k < L.ring_offsets[i + 1]; ++k) {
        const glm::dvec3 a = glm::dvec3(L.centres[L.ring[k]]) - c;
        const double u = glm::dot(a, e1), v = glm::dot(a, e2);
        m00 += u * u;
        m01 += u * v;
        m11 += v * v;
      }
      const double det = m00 * m11 - m01 * m01;
      if (!(det > 1e-6 * (m00 + m11) * (m00 + m11))) continue;
      for (uint32_t k = L.ring_offsets[i]; k < L.ring_offsets[i + 1]; ++k) {
        const glm::dvec3 a = glm::dvec3(L.centres[L.ring[k]]) - c;
        const double u = glm::dot(a, e1), v = glm::dot(a, e2);
        const double wu = (m11 * u - m01 * v) / det, wv = (m00 * v - m01 * u) / det;
        L.fit[k] = glm::vec3(e1 * wu + e2 * wv);
      }
    }
  });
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

namespace {

// Channel c of a plane's value at offset d from its centre: base + slope_c . d, the slope stored
// by axis (x of the 4 channels, then y, then z).
float Affine(float base, const float* slope, int c, const glm::vec3& d) {
  return base + slope[c] * d.x + slope[4 + c] * d.y + slope[8 + c] * d.z;
}

}  // namespace

void AdaptiveSampler::Predict(int step, Scratch* s, bool depth) const {
  // Every triangle of the level starts with the plane of its parent, slope included; the
  // children of split parents are traced over it.
  const Level& L = levels_[size_t(step)];
  const Level& up = levels_[size_t(step) - 1];
  const float* up_rgb = s->rgb[size_t(step) - 1].data();
  const float* up_depth = s->depth[size_t(step) - 1].data();
  const float* up_slope = s->slope[size_t(step) - 1].data();
  float* rgb = s->rgb[size_t(step)].data();
  float* slope = s->slope[size_t(step)].data();
  for (size_t i = 0; i < L.triangles.size(); ++i) {
    const uint32_t q = L.parent[i];
    const glm::vec3 d = L.centres[i] - up.centres[q];
    const float* g = up_slope + q * kSlope;
    for (int c = 0; c < 3; ++c) rgb[i * 3 + size_t(c)] = Affine(up_rgb[q * 3 + c], g, c, d);
    if (depth) {
      const float z = up_depth[q];
      s->depth[size_t(step)][i] = z == kBackgroundDepth ? z : Affine(z, g, 3, d);
    }
    std::copy_n(g, kSlope, slope + i * kSlope);
  }
}

bool AdaptiveSampler::Split(int step, uint32_t i, Scratch* s, bool depth) const {
  const Level& L = levels_[size_t(step)];
  float* slope = s->slope[size_t(step)].data() + size_t(i) * kSlope;
  const bool split = SplitWithSlope(L, i, s->rgb[size_t(step)].data(),
                                    s->depth[size_t(step)].data(), depth, slope);
  if (split) std::fill_n(slope, kSlope, 0.0f);  // its children are traced: no plane to hand down
  return split;
}

bool AdaptiveSampler::SplitWithSlope(const Level& L, uint32_t i, const float* rgb, const float* dep,
                                     bool depth, float* slope) const {
  if (!(tolerance_ > 0)) return true;
  // The four channels side by side (r, g, b, depth) in one 4-wide vector (GCC and Clang's
  // vector extension: SSE on x86-64), so that each neighbour is a few vector operations.
  typedef float V4 __attribute__((vector_size(16)));
  const uint32_t begin = L.ring_offsets[i], size = L.ring_offsets[i + 1] - begin;
  const bool surface = depth && dep[i] != kBackgroundDepth;
  const V4 v = {rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2], surface ? dep[i] : 0.0f};
  V4 dv[kMaxRing];
  V4 gx = {}, gy = {}, gz = {};
  for (uint32_t k = 0; k < size; ++k) {
    const uint32_t n = L.ring[begin + k];
    // A surface against background always splits; two backgrounds have no depth to fit.
    if (depth && (dep[n] != kBackgroundDepth) != surface) return true;
    const V4 u = {rgb[n * 3], rgb[n * 3 + 1], rgb[n * 3 + 2], surface ? dep[n] : 0.0f};
    const glm::vec3& w = L.fit[begin + k];
    dv[k] = u - v;
    gx += w.x * dv[k];
    gy += w.y * dv[k];
    gz += w.z * dv[k];
  }
  const float t = float(tolerance_);
  const V4 tolerance = {t, t, t, surface ? float(tolerance_ * depth_scale_) : 1.0f};
  for (uint32_t k = 0; k < size; ++k) {
    const glm::vec3& d = L.offsets[begin + k];
    const V4 r = dv[k] - (gx * d.x + gy * d.y + gz * d.z);
    const V4 magnitude = r < 0 ? -r : r;
    // NaN compares false, so it splits too.
    const auto within = magnitude < tolerance;
    if (!(within[0] && within[1] && within[2] && within[3])) return true;
  }
  for (int c = 0; c < 4; ++c) {
    slope[c] = gx[c];
    slope[4 + c] = gy[c];
    slope[8 + c] = gz[c];
  }
  return false;
}

void AdaptiveSampler::EmitLeaves(Scratch* s, int step, uint32_t i, bool depth,
                                 SampleLeaves* leaves) const {
  const Level& L = levels_[size_t(step)];
  if (step < steps_ && s->split[size_t(step)][i]) {
    for (uint32_t c = L.child_begin[i]; c < L.child_begin[i + 1]; ++c)
      EmitLeaves(s, step + 1, c, depth, leaves);
    return;
  }
  const uint32_t first = L.first[i], end = L.first[i + 1];
  leaves->starts.push_back(first);
  leaves->levels.push_back(uint8_t(LevelOf(step)));
  if (step == steps_) {  // a traced finest sample
    const float* v = &s->rgb[size_t(step)][size_t(i) * 3];
    leaves->rgb.insert(leaves->rgb.end(), v, v + 3);
    return;
  }
  // A coarser leaf: its plane, moved to its first sample, fills the finest samples it covers.
  const std::vector<glm::vec3>& finest = levels_[size_t(steps_)].centres;
  const glm::vec3 d = finest[first] - L.centres[i];
  const float* g = &s->slope[size_t(step)][size_t(i) * kSlope];
  float value[3], gradient[12];  // gradient: by channel, 3 axes each (common/leaf_model.h)
  for (int c = 0; c < 4; ++c) {
    if (c < 3) value[c] = Affine(s->rgb[size_t(step)][size_t(i) * 3 + size_t(c)], g, c, d);
    for (int a = 0; a < 3; ++a) gradient[c * 3 + a] = g[a * 4 + c];
  }
  leaves->rgb.insert(leaves->rgb.end(), value, value + 3);
  const bool several = end - first > 1;
  if (several) leaves->gradients.insert(leaves->gradients.end(), gradient, gradient + 9);
  const float* xyz = &finest[0].x;
  FillLeaf(value, several ? gradient : nullptr, 3, xyz, first, end, s->rgb[size_t(steps_)].data());
  if (!depth) return;
  const float z = s->depth[size_t(step)][i];
  const bool background = z == kBackgroundDepth;
  const float z0 = background ? z : Affine(z, g, 3, d);
  FillLeaf(&z0, background || !several ? nullptr : gradient + 9, 1, xyz, first, end,
           s->depth[size_t(steps_)].data());
}

void AdaptiveSampler::Trace(const RayScene& scene, const glm::dvec3& p, Scratch* s,
                            std::vector<float>* samples, std::vector<float>* depth,
                            SampleLeaves* leaves, TraceCounters* trace,
                            AdaptiveCounts* counts) const {
  const size_t steps = size_t(steps_) + 1;
  s->rgb.resize(steps);
  s->depth.resize(steps);
  s->slope.resize(steps);
  s->split.resize(steps);
  s->active.resize(steps);
  const bool with_depth = depth != nullptr;
  AdaptiveCounts mine;
  mine.hogels = 1;
  int64_t traced = 0;
  for (int j = 0; j <= steps_; ++j) {
    const size_t count = levels_[size_t(j)].triangles.size();
    std::vector<uint32_t>& active = s->active[size_t(j)];
    s->rgb[size_t(j)].resize(count * 3);
    if (with_depth) s->depth[size_t(j)].resize(count);
    if (j < steps_) s->slope[size_t(j)].resize(count * kSlope);
    active.clear();
    if (j == 0) {
      for (uint32_t i = 0; i < uint32_t(count); ++i) active.push_back(i);
    } else {
      // The finest level's untraced samples are filled from their leaves (EmitLeaves).
      if (j < steps_) Predict(j, s, with_depth);
      const Level& up = levels_[size_t(j) - 1];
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
    for (uint32_t i : active) split[i] = Split(j, i, s, with_depth);
  }
  mine.traced_min = mine.traced_max = traced;
  leaves->starts.clear();
  leaves->levels.clear();
  leaves->rgb.clear();
  leaves->gradients.clear();
  for (uint32_t i = 0; i < uint32_t(levels_[0].triangles.size()); ++i)
    EmitLeaves(s, 0, i, with_depth, leaves);
  mine.leaves = int64_t(leaves->starts.size());
  // The finest level is the selection: handed over, not copied (the caller's buffers become this
  // scratch's for the next hogel, which overwrites them).
  samples->swap(s->rgb[size_t(steps_)]);
  if (depth) depth->swap(s->depth[size_t(steps_)]);
  counts->Add(mine);
}

}  // namespace hogel
