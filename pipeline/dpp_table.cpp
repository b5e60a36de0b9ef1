#include "pipeline/dpp_table.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "common/binary.h"
#include "common/error.h"
#include "common/geodesic.h"
#include "common/image.h"
#include "common/parallel.h"
#include "common/stats.h"

namespace hogel {
namespace {

using Corners = std::array<glm::dvec3, 3>;

int CornerIndex(const Corners& c, const glm::dvec3& w) {
  for (int i = 0; i < 3; ++i)
    if (c[i] == w) return i;
  return -1;
}

// Adjacency queries on one direction set, memoised (one instance per worker thread).
class Adjacency {
 public:
  explicit Adjacency(const DirectionSet& set) : set_(set) {}

  // The triangle across edge (corner e, corner e+1) of t.
  int64_t Neighbour(int64_t t, int e) {
    auto [it, fresh] = neighbours_.try_emplace(t * 3 + e, -1);
    if (!fresh) return it->second;
    const Corners c = set_.Corners(t);
    const glm::dvec3 &u = c[e], &v = c[(e + 1) % 3];
    const glm::dvec3 n = glm::normalize(glm::cross(u, v));
    const glm::dvec3 centre = set_.Sample(t);
    const int64_t nb = set_.Locate(glm::normalize(centre - 2 * glm::dot(centre, n) * n));
    const Corners nc = set_.Corners(nb);
    if (nb == t || CornerIndex(nc, u) < 0 || CornerIndex(nc, v) < 0) {
      throw std::logic_error("DPP adjacency: no neighbour found across an edge of triangle " +
                             std::to_string(t));
    }
    return it->second = nb;
  }

  // A vertex ring and, once the table numbers its vertices, its vertex id.
  struct RingEntry {
    std::vector<int64_t> ring;
    uint32_t id = 0;
  };

  // The triangles around vertex `w`, which is a corner of t (5 or 6 of them), sorted.
  RingEntry& Ring(int64_t t, const glm::dvec3& w) {
    auto [it, fresh] = rings_.try_emplace(Key(w));
    if (!fresh) return it->second;
    std::vector<int64_t>& ring = it->second.ring;
    int64_t x = t;
    for (int step = 0; step < 7; ++step) {
      ring.push_back(x);
      int j = CornerIndex(set_.Corners(x), w);
      x = Neighbour(x, j);  // across (w, next corner): always the same way round w
      if (x == t) break;
    }
    if (x != t || ring.size() < 5) throw std::logic_error("DPP adjacency: broken vertex ring");
    std::sort(ring.begin(), ring.end());
    return it->second;
  }

  // Every ring met so far (each vertex once per Adjacency; map entries stay in place).
  template <typename F>
  void ForEachRing(F&& f) {
    for (auto& [key, entry] : rings_) f(entry);
  }

 private:
  struct VecKey {
    double x, y, z;
    bool operator<(const VecKey& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
  };
  static VecKey Key(const glm::dvec3& w) { return {w.x, w.y, w.z}; }

  const DirectionSet& set_;
  std::unordered_map<int64_t, int64_t> neighbours_;
  std::map<VecKey, RingEntry> rings_;
};

double Det(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  return glm::dot(a, glm::cross(b, c));
}

// One pixel's linear-kernel taps before compaction: samples t and n and the ring of vertex w.
// Trivially constructible: the table build allocates one per printer pixel without filling it.
struct PixelTaps {
  int64_t t, n;
  Adjacency::RingEntry* ring;  // owned by the Adjacency cache; null: constant kernel
  double l[3];                 // weights of t, n and the vertex
};

// Linear-kernel taps of direction d (see the header).
PixelTaps LinearTaps(const DirectionSet& set, Adjacency& adj, const glm::dvec3& d) {
  const int64_t t = set.Locate(d);
  const Corners c = set.Corners(t);
  const glm::dvec3& ct = set.Sample(t);
  // The part of T at edge (c[e], c[e+1]): d between the arcs ct-c[e] and ct-c[e+1].
  int edge = 0;
  double best = -1e300;
  for (int e = 0; e < 3; ++e) {
    double s0 = glm::dot(d, glm::cross(ct, c[e]));
    double s1 = -glm::dot(d, glm::cross(ct, c[(e + 1) % 3]));
    double score = std::min(s0, s1);
    if (score > best) {
      best = score;
      edge = e;
    }
  }
  PixelTaps p;
  p.t = t;
  p.n = adj.Neighbour(t, edge);
  const glm::dvec3& cn = set.Sample(p.n);
  const glm::dvec3 &u = c[edge], &v = c[(edge + 1) % 3];
  const glm::dvec3 split = glm::cross(ct, cn);
  const double side_d = glm::dot(d, split), side_u = glm::dot(u, split);
  const glm::dvec3& w = (side_d == 0 || (side_d > 0) == (side_u > 0)) ? u : v;
  // Gnomonic barycentric coordinates of d in (ct, cn, w).
  const double total = Det(ct, cn, w);
  p.l[0] = Det(d, cn, w) / total;
  p.l[1] = Det(ct, d, w) / total;
  p.l[2] = Det(ct, cn, d) / total;
  double sum = 0;
  for (double& x : p.l) sum += (x = std::max(0.0, x));
  for (double& x : p.l) x /= sum;
  p.ring = &adj.Ring(t, w);
  return p;
}

}  // namespace

std::vector<std::pair<uint32_t, double>> DppTable::SampleWeights(size_t pixel) const {
  std::map<uint32_t, double> w;
  const uint32_t d = uint32_t(triangles.size());
  for (int k = 0; k < taps_per_pixel; ++k) {
    uint32_t index = taps[pixel * taps_per_pixel + k];
    double weight = weights[pixel * taps_per_pixel + k];
    if (index < d) {
      w[index] += weight;
      continue;
    }
    const uint32_t v = index - d, begin = ring_offsets[v], end = ring_offsets[v + 1];
    for (uint32_t m = begin; m < end; ++m) w[ring_members[m]] += weight / double(end - begin);
  }
  return {w.begin(), w.end()};
}

void DppTable::SamplesOf(size_t pixel, std::vector<uint32_t>* out) const {
  const uint32_t d = uint32_t(triangles.size());
  for (int k = 0; k < taps_per_pixel; ++k) {
    if (weights[pixel * taps_per_pixel + k] == 0) continue;
    const uint32_t index = taps[pixel * taps_per_pixel + k];
    if (index < d) {
      out->push_back(index);
      continue;
    }
    const uint32_t v = index - d;
    out->insert(out->end(), ring_members.begin() + ring_offsets[v],
                ring_members.begin() + ring_offsets[v + 1]);
  }
}

void DppTable::Gather(const float* samples, std::vector<float>* vertices, float* out,
                      size_t pixels) const {
  PrepareGather(samples, vertices);
  GatherPixels(*vertices, 0, pixels, out);
}

void DppTable::PrepareGather(const float* samples, std::vector<float>* vertices) const {
  const size_t d = triangles.size();
  // Samples first, then the vertex values, in one array the taps index.
  vertices->resize((d + size_t(Vertices())) * 3);
  float* ext = vertices->data();
  std::copy(samples, samples + d * 3, ext);
  for (int64_t v = 0; v < Vertices(); ++v) {
    float r = 0, g = 0, b = 0;
    const uint32_t begin = ring_offsets[v], end = ring_offsets[v + 1];
    for (uint32_t m = begin; m < end; ++m) {
      const float* s = samples + size_t(ring_members[m]) * 3;
      r += s[0];
      g += s[1];
      b += s[2];
    }
    const float inv = 1.0f / float(end - begin);
    float* o = ext + (d + size_t(v)) * 3;
    o[0] = r * inv;
    o[1] = g * inv;
    o[2] = b * inv;
  }
}

void DppTable::GatherPixels(const std::vector<float>& vertices, size_t first, size_t count,
                            float* out) const {
  const float* ext = vertices.data();
  const int n = taps_per_pixel;
  const uint32_t* idx = taps.data() + first * n;
  const float* w = weights.data() + first * n;
  for (size_t i = 0; i < count; ++i, out += 3, idx += n, w += n) AccumulateRgb(ext, idx, w, n, out);
}

namespace {

// Every printer pixel's taps, in parallel over rows; each pixel's result depends only on its
// direction, so the table is the same for any thread count. Ring pointers stay valid as long as
// `adjacency` (one cache per worker slot) lives. PixelTaps is trivial: the array is not zeroed.
void FillPixelTaps(const DirectionSet& set, const Window& w, bool linear,
                   std::vector<std::unique_ptr<Adjacency>>* adjacency, LargeArray<PixelTaps>* out) {
  LargeArray<PixelTaps>& pixel_taps = *out;
  adjacency->resize(MaxWorkerSlots());
  ParallelFor(size_t(w.height), 4, [&](size_t begin, size_t end, int slot) {
    std::unique_ptr<Adjacency>& a = (*adjacency)[slot];
    if (!a) a = std::make_unique<Adjacency>(set);
    for (size_t r = begin; r < end; ++r) {
      for (int c = 0; c < w.width; ++c) {
        glm::dvec3 d = Window::Direction(w.PixelToTan(c, double(r)));
        PixelTaps& p = pixel_taps[r * w.width + c];
        if (linear) {
          p = LinearTaps(set, *a, d);
        } else {
          p = {set.Locate(d), 0, nullptr, {1, 0, 0}};
        }
      }
    }
  });
}

// The selection: the samples the window needs (every ring member too), or (cone) every sample
// within the cone, which must hold those. Also how many lie inside the window.
void SelectSamples(const DirectionSet& set, const Window& w, DppSelection selection,
                   double cone_half_angle_deg, const std::vector<uint8_t>& is_needed,
                   DppTable* table) {
  std::vector<int64_t> needed;
  for (int64_t t = 0; t < set.Size(); ++t) {
    if (is_needed[size_t(t)]) needed.push_back(t);
  }
  double needed_deg = 0;
  for (int64_t t : needed) {
    needed_deg =
        std::max(needed_deg, std::acos(std::clamp(set.Sample(t).z, -1.0, 1.0)) * 180 / M_PI);
  }
  if (selection == DppSelection::kWindow) {
    table->triangles = needed;
  } else {
    double half = cone_half_angle_deg > 0 ? cone_half_angle_deg : needed_deg;
    if (half < needed_deg) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "a cone of half-angle %.3f deg misses samples the printer window needs; the "
                    "window needs at least %.3f deg at frequency %d",
                    half, needed_deg, set.Frequency());
      throw std::invalid_argument(buf);
    }
    const double cos_half = std::cos(half * M_PI / 180);
    for (int64_t t = 0; t < set.Size(); ++t) {
      if (set.Sample(t).z >= cos_half || is_needed[size_t(t)]) table->triangles.push_back(t);
    }
    table->cone_half_angle_deg = half;
  }
  for (int64_t t : table->triangles) {
    const glm::dvec3& s = set.Sample(t);
    bool inside =
        s.z > 0 && std::abs(s.x / s.z) <= w.tan_half_x && std::abs(s.y / s.z) <= w.tan_half_y;
    (inside ? table->inside_window : table->margin) += 1;
  }
}

}  // namespace

DppTable BuildDppTable(const DirectionSet& set, const Window& w, DppKernel kernel,
                       DppSelection selection, double cone_half_angle_deg) {
  Stopwatch watch;
  const bool linear = kernel != DppKernel::kConstant;  // depth blends with the linear taps
  DppTable table;
  table.frequency = set.Frequency();
  table.taps_per_pixel = linear ? 3 : 1;
  const size_t pixels = size_t(w.width) * w.height;
  std::vector<std::unique_ptr<Adjacency>> adjacency;
  LargeArray<PixelTaps> pixel_taps(pixels);
  FillPixelTaps(set, w, linear, &adjacency, &pixel_taps);
  // The samples the window needs, and the vertices, numbered by their sorted rings so that the
  // numbering does not depend on the thread count. A flag per sample of the set, not a sort of
  // every pixel's taps: the same sorted, unique list. Rings come from the adjacency caches (each
  // holds every ring its pixels used), not per pixel.
  std::vector<uint8_t> is_needed(size_t(set.Size()), 0);
  for (size_t i = 0; i < pixels; ++i) {
    is_needed[size_t(pixel_taps[i].t)] = 1;
    if (linear) is_needed[size_t(pixel_taps[i].n)] = 1;
  }
  std::map<std::vector<int64_t>, uint32_t> vertex_ids;
  for (auto& a : adjacency) {
    if (!a) continue;
    a->ForEachRing([&](Adjacency::RingEntry& e) {
      for (int64_t t : e.ring) is_needed[size_t(t)] = 1;
      vertex_ids.try_emplace(e.ring, 0);
    });
  }
  SelectSamples(set, w, selection, cone_half_angle_deg, is_needed, &table);
  // Each selected triangle's place in the selection (the taps index samples by it).
  std::vector<uint32_t> index_of(size_t(set.Size()), 0);
  for (size_t i = 0; i < table.triangles.size(); ++i)
    index_of[size_t(table.triangles[i])] = uint32_t(i);
  const uint32_t d = uint32_t(table.triangles.size());
  for (auto& [ring, id] : vertex_ids) {
    id = uint32_t(table.ring_offsets.size() - 1);
    for (int64_t t : ring) table.ring_members.push_back(index_of[size_t(t)]);
    table.ring_offsets.push_back(uint32_t(table.ring_members.size()));
  }
  for (auto& a : adjacency) {
    if (a) a->ForEachRing([&](Adjacency::RingEntry& e) { e.id = vertex_ids.at(e.ring); });
  }
  const int n = table.taps_per_pixel;
  table.taps.resize(pixels * size_t(n));
  table.weights.resize(pixels * size_t(n));
  ParallelFor(pixels, 4096, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i) {
      const PixelTaps& p = pixel_taps[i];
      uint32_t* taps = &table.taps[i * size_t(n)];
      float* weights = &table.weights[i * size_t(n)];
      taps[0] = index_of[size_t(p.t)];
      weights[0] = float(p.l[0]);
      if (!linear) continue;
      taps[1] = index_of[size_t(p.n)];
      weights[1] = float(p.l[1]);
      taps[2] = d + p.ring->id;
      weights[2] = float(p.l[2]);
    }
  });
  table.build_seconds = watch.Seconds();
  return table;
}

std::string DppTableKey(int frequency, const Window& w, DppKernel kernel, DppSelection selection,
                        double cone_half_angle_deg) {
  // Hexadecimal floats: the key changes with any bit of the window's extent.
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "dpp-table %d; frequency %d; window %dx%d, tan half-angles %a %a; kernel %s; "
                "selection %s; cone %a",
                kDppTableVersion, frequency, w.width, w.height, w.tan_half_x, w.tan_half_y,
                std::string(NameOf(kernel)).c_str(), std::string(NameOf(selection)).c_str(),
                selection == DppSelection::kCone ? cone_half_angle_deg : 0.0);
  return buf;
}

LargeVector<char> EncodeDppTable(const DppTable& t) {
  LargeVector<char> out;
  out.reserve(t.Bytes() + 64);
  PutBinary(&out, uint32_t(t.frequency));
  PutBinary(&out, uint32_t(t.taps_per_pixel));
  PutBinary(&out, uint64_t(t.triangles.size()));
  PutBinary(&out, uint64_t(t.ring_offsets.size()));
  PutBinary(&out, uint64_t(t.ring_members.size()));
  PutBinary(&out, uint64_t(t.taps.size()));
  PutBinary(&out, int64_t(t.inside_window));
  PutBinary(&out, int64_t(t.margin));
  PutBinary(&out, t.cone_half_angle_deg);
  PutBinaryArray(&out, t.triangles);
  PutBinaryArray(&out, t.ring_offsets);
  PutBinaryArray(&out, t.ring_members);
  PutBinaryArray(&out, t.taps);
  PutBinaryArray(&out, t.weights);
  return out;
}

DppTable DecodeDppTable(std::string_view bytes, const std::string& path, int frequency,
                        size_t pixels, DppKernel kernel) {
  BinaryReader r(path, bytes);
  DppTable t;
  t.frequency = int(r.Get<uint32_t>("the frequency"));
  if (t.frequency != frequency) {
    r.Fail("holds frequency " + std::to_string(t.frequency) + ", expected " +
           std::to_string(frequency));
  }
  t.taps_per_pixel = int(r.Get<uint32_t>("the taps per pixel"));
  const int expected_taps = kernel == DppKernel::kConstant ? 1 : 3;
  if (t.taps_per_pixel != expected_taps) {
    r.Fail(std::to_string(t.taps_per_pixel) + " taps per pixel, expected " +
           std::to_string(expected_taps) + " for the " + std::string(NameOf(kernel)) + " kernel");
  }
  const uint64_t d = r.Get<uint64_t>("the sample count");
  const uint64_t offsets = r.Get<uint64_t>("the vertex count");
  const uint64_t members = r.Get<uint64_t>("the ring member count");
  const uint64_t taps = r.Get<uint64_t>("the tap count");
  t.inside_window = r.Get<int64_t>("the inside count");
  t.margin = r.Get<int64_t>("the margin count");
  t.cone_half_angle_deg = r.Get<double>("the cone");
  const uint64_t all = uint64_t(DppTriangleCount(frequency));
  if (d < 1 || d > all || offsets < 1 || offsets > all * 3 || members > all * 18 ||
      taps != uint64_t(pixels) * uint64_t(t.taps_per_pixel)) {
    r.Fail("impossible sizes: " + std::to_string(d) + " samples, " + std::to_string(offsets - 1) +
           " vertices, " + std::to_string(members) + " ring members, " + std::to_string(taps) +
           " taps (expected " + std::to_string(pixels * size_t(t.taps_per_pixel)) + ")");
  }
  if (t.inside_window < 0 || t.margin < 0 || uint64_t(t.inside_window) > d ||
      uint64_t(t.margin) != d - uint64_t(t.inside_window)) {
    r.Fail("inside and margin counts do not add up to the " + std::to_string(d) + " samples");
  }
  if (r.Left() != d * 8 + offsets * 4 + members * 4 + taps * 8) {
    r.Fail("size mismatch: the header announces " +
           std::to_string(d * 8 + offsets * 4 + members * 4 + taps * 8) +
           " bytes of arrays, there are " + std::to_string(r.Left()));
  }
  r.GetArray(d, "the samples", &t.triangles);
  r.GetArray(offsets, "the ring offsets", &t.ring_offsets);
  r.GetArray(members, "the ring members", &t.ring_members);
  r.GetArray(taps, "the taps", &t.taps);
  r.GetArray(taps, "the weights", &t.weights);
  for (size_t i = 0; i < t.triangles.size(); ++i) {
    if (t.triangles[i] < 0 || uint64_t(t.triangles[i]) >= all ||
        (i > 0 && t.triangles[i] <= t.triangles[i - 1])) {
      r.Fail("sample " + std::to_string(i) + " (triangle " + std::to_string(t.triangles[i]) +
             ") is out of range or out of order");
    }
  }
  if (t.ring_offsets[0] != 0 || t.ring_offsets.back() != members)
    r.Fail("ring offsets do not span the ring members");
  for (size_t v = 1; v < t.ring_offsets.size(); ++v) {
    if (t.ring_offsets[v] <= t.ring_offsets[v - 1])
      r.Fail("vertex " + std::to_string(v - 1) + " has an empty ring");
  }
  for (uint32_t m : t.ring_members) {
    if (m >= d) r.Fail("a ring member (" + std::to_string(m) + ") is not a sample");
  }
  const uint64_t indices = d + (offsets - 1);
  const size_t n = size_t(t.taps_per_pixel);
  for (size_t i = 0; i < pixels; ++i) {
    double sum = 0;
    for (size_t k = 0; k < n; ++k) {
      const float wk = t.weights[i * n + k];
      if (t.taps[i * n + k] >= indices || !(wk >= 0)) {
        r.Fail("pixel " + std::to_string(i) + " has a tap out of range or a negative weight");
      }
      sum += wk;
    }
    if (std::abs(sum - 1) > 1e-4)
      r.Fail("pixel " + std::to_string(i) + "'s weights sum to " + std::to_string(sum));
  }
  return t;
}

namespace {

DppTable BuildAndKeep(const DirectionSet& set, const Window& printer, DppKernel kernel,
                      DppSelection selection, double cone_half_angle_deg, TableCache* cache,
                      const std::string& key, TableSource* source) {
  DppTable table = BuildDppTable(set, printer, kernel, selection, cone_half_angle_deg);
  *source = TableSource::kBuilt;
  if (cache) cache->Keep("dpp", key, EncodeDppTable(table));
  return table;
}

}  // namespace

std::string SampledEntriesProblem(const DppTable& table, const DirectionSet& set,
                                  const Window& printer, DppKernel kernel, int count,
                                  uint64_t seed) {
  const bool linear = kernel != DppKernel::kConstant;
  const size_t pixels = size_t(printer.width) * printer.height;
  const size_t d = table.triangles.size();
  Adjacency adjacency(set);
  std::mt19937_64 pick(seed);
  // A tap as the triangle it stands for, and its weight as the table stores it.
  auto sample = [&](size_t i, int k) {
    return table.triangles[table.taps[i * table.taps_per_pixel + k]];
  };
  auto weight = [&](size_t i, int k) { return table.weights[i * table.taps_per_pixel + k]; };
  auto close = [](float stored, double derived) { return std::abs(stored - derived) <= 1e-6; };
  for (int probe = 0; probe < count; ++probe) {
    const size_t i = size_t(pick() % pixels);
    const int c = int(i % size_t(printer.width)), r = int(i / size_t(printer.width));
    const glm::dvec3 dir = Window::Direction(printer.PixelToTan(c, r));
    const std::string where = "pixel (" + std::to_string(c) + ", " + std::to_string(r) + ")";
    if (!linear) {
      if (sample(i, 0) != set.Locate(dir) || weight(i, 0) != 1.0f)
        return where + " is not its pencil's";
      continue;
    }
    const PixelTaps p = LinearTaps(set, adjacency, dir);
    if (sample(i, 0) != p.t || sample(i, 1) != p.n || !close(weight(i, 0), p.l[0]) ||
        !close(weight(i, 1), p.l[1]) || !close(weight(i, 2), p.l[2])) {
      return where + " has other samples or weights than its direction gives";
    }
    const uint32_t v = table.taps[i * 3 + 2] - uint32_t(d);
    std::vector<int64_t> ring;
    for (uint32_t m = table.ring_offsets[v]; m < table.ring_offsets[v + 1]; ++m) {
      ring.push_back(table.triangles[table.ring_members[m]]);
    }
    if (ring != p.ring->ring) return where + " blends another vertex ring than its direction's";
  }
  return "";
}

DppTable FindOrBuildDppTable(const DirectionSet& set, const Window& printer, DppKernel kernel,
                             DppSelection selection, double cone_half_angle_deg, TableCache* cache,
                             TableSource* source) {
  const char* kind = "dpp";
  const std::string key =
      DppTableKey(set.Frequency(), printer, kernel, selection, cone_half_angle_deg);
  if (cache) {
    if (std::optional<CachedBytes> cached = cache->Find(kind, key)) {
      try {
        DppTable table = DecodeDppTable(cached->bytes, "the cached DPP table", set.Frequency(),
                                        size_t(printer.width) * printer.height, kernel);
        // A table is trusted only as far as it can be re-derived: a random sample of its pixels,
        // drawn anew each run (the output does not depend on the draw: a table that fails is
        // built instead).
        const std::string problem = SampledEntriesProblem(table, set, printer, kernel,
                                                          kCheckedPixels, std::random_device{}());
        if (problem.empty()) {
          *source = TableSource::kCache;
          return table;
        }
        cache->Reject(kind, key, "not the table this configuration gives: " + problem);
        return BuildAndKeep(set, printer, kernel, selection, cone_half_angle_deg, cache, key,
                            source);
      } catch (const InputError& e) {
        cache->Reject(kind, key, e.Items().empty() ? e.what() : e.Items()[0].message);
      }
    }
  }
  return BuildAndKeep(set, printer, kernel, selection, cone_half_angle_deg, cache, key, source);
}

std::vector<std::pair<int64_t, double>> DppWeightsAt(const DirectionSet& set, const glm::dvec3& d,
                                                     DppKernel kernel) {
  if (kernel == DppKernel::kConstant) return {{set.Locate(d), 1.0}};
  Adjacency adjacency(set);
  PixelTaps p = LinearTaps(set, adjacency, d);
  std::map<int64_t, double> w;
  w[p.t] += p.l[0];
  w[p.n] += p.l[1];
  for (int64_t r : p.ring->ring) w[r] += p.l[2] / double(p.ring->ring.size());
  return {w.begin(), w.end()};
}

double RectangleSolidAngle(double x0, double x1, double y0, double y1) {
  auto f = [](double x, double y) { return std::atan(x * y / std::sqrt(1 + x * x + y * y)); };
  return f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0);
}

double MaxPixelSolidAngle(const Window& w) {
  // The pixel solid angle falls off with distance from the centre: check the pixels around it.
  double best = 0;
  const glm::dvec2 size = w.PixelSizeTan();
  for (int c = std::max(0, w.width / 2 - 1); c <= std::min(w.width - 1, w.width / 2); ++c)
    for (int r = std::max(0, w.height / 2 - 1); r <= std::min(w.height - 1, w.height / 2); ++r) {
      glm::dvec2 t = w.PixelToTan(c, r);
      best = std::max(best, RectangleSolidAngle(t.x - size.x / 2, t.x + size.x / 2,
                                                t.y - size.y / 2, t.y + size.y / 2));
    }
  return best;
}

double SeedWindowSolidAngle(double fov_x_deg, double fov_y_deg) {
  const double deg = M_PI / 180;
  return 2 * fov_x_deg * deg * std::sin(0.5 * fov_y_deg * deg);
}

double ExactWindowSolidAngle(double fov_x_deg, double fov_y_deg) {
  const double deg = M_PI / 180;
  return 4 * std::asin(std::sin(0.5 * fov_x_deg * deg) * std::sin(0.5 * fov_y_deg * deg));
}

double PredictedDppRatio(double window_solid_angle, double fov_x_deg, double fov_y_deg) {
  const double deg = M_PI / 180;
  return window_solid_angle /
         (4 * std::tan(0.5 * fov_x_deg * deg) * std::tan(0.5 * fov_y_deg * deg));
}

int MatchFrequency(const Window& window) {
  const double target = MaxPixelSolidAngle(window);
  // No frequency's largest sample is smaller than its mean, 4 pi / (20 n^2): start there.
  const double lowest = std::floor(std::sqrt(4 * M_PI / (20 * target)));
  for (int n = int(std::clamp(lowest, 1.0, double(DirectionSet::kMaxFrequency) + 1));
       n <= DirectionSet::kMaxFrequency; ++n) {
    if (DirectionSet::FrequencyMaxSolidAngle(n) <= target) return n;
  }
  return -1;
}

int MatchLevel(const Window& window) {
  const double target = MaxPixelSolidAngle(window);
  for (int level = 0; level <= DirectionSet::kMaxLevel; ++level) {
    if (DirectionSet::FrequencyMaxSolidAngle(1 << level) <= target) return level;
  }
  return -1;
}

std::vector<glm::dvec3> PencilDirections(const DirectionSet& set, int64_t triangle, int n,
                                         int level) {
  if (level < 0 || level == set.Levels()) {
    if (n <= 1) return {set.Sample(triangle)};
    level = set.Levels();
  }
  const auto c = set.Corners(triangle, level);
  if (n <= 1) return {glm::normalize(c[0] + c[1] + c[2])};
  auto point = [&](double i, double j) {
    return c[0] + (c[1] - c[0]) * (i / n) + (c[2] - c[0]) * (j / n);
  };
  std::vector<glm::dvec3> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      out.push_back(glm::normalize(point(i, j) + point(i + 1, j) + point(i, j + 1)));
      if (i + j < n - 1) {
        out.push_back(glm::normalize(point(i + 1, j) + point(i + 1, j + 1) + point(i, j + 1)));
      }
    }
  return out;
}

}  // namespace hogel
