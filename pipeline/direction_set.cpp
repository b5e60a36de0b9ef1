#include "pipeline/direction_set.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "common/parallel.h"

namespace hogel {
namespace {

glm::dvec3 Mid(const glm::dvec3& p, const glm::dvec3& q) {
  return glm::normalize(p + q);
}

struct Tri {
  glm::dvec3 a, b, c;
};

Tri Child(const Tri& t, int k) {
  const glm::dvec3 ab = Mid(t.a, t.b), bc = Mid(t.b, t.c), ca = Mid(t.c, t.a);
  switch (k) {
    case 0:
      return {t.a, ab, ca};
    case 1:
      return {ab, t.b, bc};
    case 2:
      return {ca, bc, t.c};
    default:
      return {bc, ca, ab};
  }
}

// Which child of `t` contains d: the corner child on whose side of the inner edge d lies, else
// the centre child (so ties on inner edges go to the centre).
int ChildContaining(const Tri& t, const glm::dvec3& d) {
  const glm::dvec3 ab = Mid(t.a, t.b), bc = Mid(t.b, t.c), ca = Mid(t.c, t.a);
  if (glm::dot(d, glm::cross(ab, ca)) > 0) return 0;
  if (glm::dot(d, glm::cross(bc, ab)) > 0) return 1;
  if (glm::dot(d, glm::cross(ca, bc)) > 0) return 2;
  return 3;
}

Tri BaseTri(int f) {
  const auto& v = DirectionSet::BaseVertices();
  const auto& face = DirectionSet::BaseFaces()[f];
  return {v[face[0]], v[face[1]], v[face[2]]};
}

// The unit normals of each base face's edge planes, edge e from corner e to corner e + 1 (inward:
// d is inside the face when all three dot products are >= 0), and the face's angular height.
struct BaseEdges {
  glm::dvec3 normal[3];
  double height;
};
const std::array<BaseEdges, 20>& BaseFaceEdges() {
  static const std::array<BaseEdges, 20> edges = [] {
    std::array<BaseEdges, 20> out;
    for (int f = 0; f < 20; ++f) {
      const Tri t = BaseTri(f);
      const glm::dvec3 c[3] = {t.a, t.b, t.c};
      for (int e = 0; e < 3; ++e)
        out[size_t(f)].normal[e] = glm::normalize(glm::cross(c[e], c[(e + 1) % 3]));
      out[size_t(f)].height = std::asin(glm::dot(t.c, out[size_t(f)].normal[0]));
    }
    return out;
  }();
  return edges;
}

void Leaves(const Tri& t, int levels_left, glm::dvec3** sample, double** area) {
  if (levels_left == 0) {
    if (sample) *(*sample)++ = glm::normalize(t.a + t.b + t.c);
    *(*area)++ = SphericalTriangleArea(t.a, t.b, t.c);
    return;
  }
  for (int k = 0; k < 4; ++k) Leaves(Child(t, k), levels_left - 1, sample, area);
}

// The point a fraction t of the way along the arc from p to q (p and q exactly at the ends).
glm::dvec3 Slerp(const glm::dvec3& p, const glm::dvec3& q, double t) {
  if (t == 0) return p;
  if (t == 1) return q;
  const double omega = std::atan2(glm::length(glm::cross(p, q)), glm::dot(p, q));
  const double s = std::sin(omega);
  return p * (std::sin((1 - t) * omega) / s) + q * (std::sin(t * omega) / s);
}

// Grid vertex (i, j) of a face has weights i, j and l = b - i - j on the face's corners 0, 1, 2;
// the vertices are stored row by row of i.
size_t VertexIndex(int b, int i, int j) {
  return size_t(i) * (b + 1) - size_t(i) * (i - 1) / 2 + j;
}
size_t VerticesPerFace(int b) {
  return size_t(b + 1) * (b + 2) / 2;
}

// The b x b grid vertices of base face f (see the header).
std::vector<glm::dvec3> FaceGrid(int f, int b) {
  const auto& v = DirectionSet::BaseVertices();
  const auto& id = DirectionSet::BaseFaces()[f];
  const glm::dvec3 corner[3] = {v[id[0]], v[id[1]], v[id[2]]};
  // On the base edge from corner x (weight wx) to corner y (weight wy): always computed from the
  // end with the lower vertex id, so that both faces along the edge get the same bits.
  auto edge = [&](int x, int y, int wx, int wy) {
    return id[x] < id[y] ? Slerp(corner[x], corner[y], double(wy) / b)
                         : Slerp(corner[y], corner[x], double(wx) / b);
  };
  // From corner r towards corners p and q (weights wp, wq > 0 in total): the arcs' points at the
  // fraction (wp + wq) / b, and the point between them at the fraction wq / (wp + wq).
  auto from = [&](int p, int q, int r, int wp, int wq) {
    const double s = double(wp + wq) / b;
    return Slerp(Slerp(corner[r], corner[p], s), Slerp(corner[r], corner[q], s),
                 double(wq) / (wp + wq));
  };
  std::vector<glm::dvec3> out(VerticesPerFace(b));
  for (int i = 0; i <= b; ++i) {
    for (int j = 0; i + j <= b; ++j) {
      const int l = b - i - j;
      glm::dvec3& p = out[VertexIndex(b, i, j)];
      if (i == b)
        p = corner[0];
      else if (j == b)
        p = corner[1];
      else if (l == b)
        p = corner[2];
      else if (l == 0)
        p = edge(0, 1, i, j);
      else if (i == 0)
        p = edge(1, 2, j, l);
      else if (j == 0)
        p = edge(2, 0, l, i);
      else
        p = glm::normalize(from(0, 1, 2, i, j) + from(1, 2, 0, j, l) + from(2, 0, 1, l, i));
    }
  }
  return out;
}

// Grid triangles: up (i, j) has corners (i+1, j), (i, j+1), (i, j), so that at b = 1 it is the
// base face itself in its own corner order; down (i, j) has (i+1, j), (i+1, j+1), (i, j+1).
Tri MakeGridTri(const glm::dvec3* verts, int b, int i, int j, bool up) {
  auto p = [&](int a, int c) { return verts[VertexIndex(b, a, c)]; };
  if (up) return {p(i + 1, j), p(i, j + 1), p(i, j)};
  return {p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)};
}

// n = b * 2^levels with b odd (the grid frequency and the midpoint levels below it).
void SplitFrequency(int n, int* b, int* levels) {
  *b = n;
  *levels = 0;
  while (*b % 2 == 0) {
    *b /= 2;
    ++*levels;
  }
}

void CheckFrequency(int frequency) {
  if (frequency < 1 || frequency > DirectionSet::kMaxFrequency) {
    throw std::invalid_argument("DPP frequency " + std::to_string(frequency) + " is outside 1.." +
                                std::to_string(DirectionSet::kMaxFrequency));
  }
}

}  // namespace

double SphericalTriangleArea(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  double numerator = std::abs(glm::dot(a, glm::cross(b, c)));
  double denominator = 1.0 + glm::dot(a, b) + glm::dot(b, c) + glm::dot(c, a);
  return 2.0 * std::atan2(numerator, denominator);
}

const std::array<glm::dvec3, 12>& DirectionSet::BaseVertices() {
  // Poles on +y and -y; two rings of five at latitude +-atan(1/2). Longitude is measured from +z
  // toward +x; the upper ring starts at longitude 0, the lower one is offset by 36 degrees.
  static const std::array<glm::dvec3, 12> v = [] {
    std::array<glm::dvec3, 12> out;
    const double lat = std::atan(0.5);
    out[0] = {0, 1, 0};
    out[11] = {0, -1, 0};
    for (int i = 0; i < 5; ++i) {
      double up = 2 * M_PI * i / 5, down = up + M_PI / 5;
      out[1 + i] = {std::cos(lat) * std::sin(up), std::sin(lat), std::cos(lat) * std::cos(up)};
      out[6 + i] = {std::cos(lat) * std::sin(down), -std::sin(lat), std::cos(lat) * std::cos(down)};
    }
    return out;
  }();
  return v;
}

const std::array<std::array<int, 3>, 20>& DirectionSet::BaseFaces() {
  static const std::array<std::array<int, 3>, 20> faces = [] {
    std::array<std::array<int, 3>, 20> f;
    for (int i = 0; i < 5; ++i) {
      int u0 = 1 + i, u1 = 1 + (i + 1) % 5, l0 = 6 + i, l1 = 6 + (i + 1) % 5;
      f[i] = {0, u0, u1};        // around the +y pole
      f[5 + i] = {u0, l0, u1};   // middle band, pointing down
      f[10 + i] = {u1, l0, l1};  // middle band, pointing up
      f[15 + i] = {11, l1, l0};  // around the -y pole
    }
    const auto& v = BaseVertices();
    for (auto& face : f) {  // make every face counter-clockwise seen from outside
      if (glm::dot(v[face[0]], glm::cross(v[face[1]], v[face[2]])) < 0) std::swap(face[1], face[2]);
    }
    return f;
  }();
  return faces;
}

DirectionSet DirectionSet::AtFrequency(int frequency) {
  CheckFrequency(frequency);
  return DirectionSet(frequency);
}

DirectionSet DirectionSet::AtLevel(int level) {
  if (level < 0 || level > kMaxLevel) {
    throw std::invalid_argument("DPP level " + std::to_string(level) + " is outside 0.." +
                                std::to_string(kMaxLevel));
  }
  return DirectionSet(1 << level);
}

DirectionSet::DirectionSet(int frequency) : frequency_(frequency) {
  SplitFrequency(frequency, &grid_, &levels_);
  const int b = grid_;
  // The order of a face's grid triangles, the same for every face: bands of four rows, from the
  // face's third corner, each band column by column (alternately up and down the band) and the
  // bands alternately left to right and right to left. Consecutive triangles share an edge within
  // a column, and 16 consecutive ones cover about 2 columns x 4 rows: compact packets for tracing.
  grid_rank_.assign(size_t(b) * b * 2, -1);
  for (int i0 = 0, band = 0; i0 < b; i0 += 4, ++band) {
    const int last_j = b - 1 - i0;  // the band's first row is its longest
    for (int step = 0; step <= last_j; ++step) {
      const int j = band % 2 == 0 ? step : last_j - step;
      std::vector<GridTri> column;
      for (int i = i0; i < std::min(i0 + 4, b - j); ++i) {
        column.push_back({i, j, true});
        if (i + j <= b - 2) column.push_back({i, j, false});
      }
      if (step % 2 == 1) std::reverse(column.begin(), column.end());
      for (const GridTri& g : column) {
        grid_rank_[(size_t(g.i) * b + g.j) * 2 + (g.up ? 0 : 1)] = int64_t(grid_order_.size());
        grid_order_.push_back(g);
      }
    }
  }
  const size_t per_face = VerticesPerFace(b);
  grid_vertices_.resize(20 * per_face);
  ParallelFor(20, 1, [&](size_t begin, size_t end, int) {
    for (size_t f = begin; f < end; ++f) {
      std::vector<glm::dvec3> grid = FaceGrid(int(f), b);
      std::copy(grid.begin(), grid.end(), grid_vertices_.begin() + f * per_face);
    }
  });
  const int64_t grid_tris = int64_t(20) * b * b, leaves = int64_t(1) << (2 * levels_);
  samples_.resize(size_t(grid_tris * leaves));
  solid_angles_.resize(samples_.size());
  ParallelFor(size_t(grid_tris), 1, [&](size_t begin, size_t end, int) {
    for (size_t g = begin; g < end; ++g) {
      glm::dvec3* s = &samples_[g * leaves];
      double* a = &solid_angles_[g * leaves];
      const auto c =
          GridCorners(int(g / (size_t(b) * b)), GridTriangle(int64_t(g % (size_t(b) * b))));
      Leaves({c[0], c[1], c[2]}, levels_, &s, &a);
    }
  });
  max_solid_angle_ = 0;
  min_solid_angle_ = std::numeric_limits<double>::max();
  for (double a : solid_angles_) {
    max_solid_angle_ = std::max(max_solid_angle_, a);
    min_solid_angle_ = std::min(min_solid_angle_, a);
  }
}

double DirectionSet::FrequencyMaxSolidAngle(int frequency) {
  CheckFrequency(frequency);
  // Pure geometry, the same for every job: computed once per frequency and kept.
  static std::array<std::atomic<double>, kMaxFrequency + 1> cache{};
  double v = cache[size_t(frequency)].load();
  if (v != 0) return v;
  int b, levels;
  SplitFrequency(frequency, &b, &levels);
  const std::vector<glm::dvec3> grid = FaceGrid(0, b);
  std::vector<double> best(MaxWorkerSlots(), 0.0);
  // Row by row of face 0's grid (the order does not matter here): row i has the up triangles
  // j = 0 .. b-1-i and the down ones j = 0 .. b-2-i.
  ParallelFor(size_t(b), 1, [&](size_t begin, size_t end, int slot) {
    std::vector<double> areas(size_t(1) << (2 * levels));
    for (int i = int(begin); i < int(end); ++i)
      for (int j = 0; i + j < b; ++j)
        for (bool up : {true, false}) {
          if (!up && i + j > b - 2) continue;
          double* a = areas.data();
          Leaves(MakeGridTri(grid.data(), b, i, j, up), levels, nullptr, &a);
          for (double x : areas) best[size_t(slot)] = std::max(best[size_t(slot)], x);
        }
  });
  v = *std::max_element(best.begin(), best.end());
  cache[size_t(frequency)].store(v);
  return v;
}

DirectionSet::GridTri DirectionSet::GridTriangle(int64_t s) const {
  return grid_order_[size_t(s)];
}

int64_t DirectionSet::GridIndex(int i, int j, bool up) const {
  return grid_rank_[(size_t(i) * grid_ + j) * 2 + (up ? 0 : 1)];
}

const glm::dvec3& DirectionSet::GridVertex(int face, int i, int j) const {
  return grid_vertices_[size_t(face) * VerticesPerFace(grid_) + VertexIndex(grid_, i, j)];
}

std::array<glm::dvec3, 3> DirectionSet::GridCorners(int face, const GridTri& g) const {
  const Tri t = MakeGridTri(&GridVertex(face, 0, 0), grid_, g.i, g.j, g.up);
  return {t.a, t.b, t.c};
}

std::array<glm::dvec3, 3> DirectionSet::Corners(int64_t t, int level) const {
  if (level < 0) level = levels_;
  const int64_t g = t >> (2 * level), per_face = int64_t(grid_) * grid_;
  const auto c = GridCorners(int(g / per_face), GridTriangle(g % per_face));
  Tri tri{c[0], c[1], c[2]};
  for (int l = level - 1; l >= 0; --l) tri = Child(tri, int((t >> (2 * l)) & 3));
  return {tri.a, tri.b, tri.c};
}

int64_t DirectionSet::LocateInFace(int face, const glm::dvec3& d) const {
  const int b = grid_;
  if (b == 1) return 0;
  // A first guess from d's angular distances to the face's edges (the grid's rows are nearly at
  // equal angles), then a walk across the edges d lies outside of, by exact side tests.
  const BaseEdges& edges = BaseFaceEdges()[size_t(face)];
  // Corner 0's weight is its distance from the opposite edge (1 -> 2), and so on.
  auto weight = [&](int opposite_edge) {
    return std::max(
        0.0,
        std::asin(std::clamp(glm::dot(d, edges.normal[opposite_edge]), -1.0, 1.0)) / edges.height);
  };
  const double wa = weight(1), wb = weight(2), wc = weight(0), sum = std::max(wa + wb + wc, 1e-300);
  const double fi = b * wa / sum, fj = b * wb / sum;
  int i = std::clamp(int(fi), 0, b - 1);
  int j = std::clamp(int(fj), 0, b - 1 - i);
  bool up = (fi - i) + (fj - j) < 1 || i + j == b - 1;
  for (int step = 0; step < 4 * b + 16; ++step) {
    const auto c = GridCorners(face, {i, j, up});
    // Across which edge, if any: the one d is furthest outside of, among those inside the face.
    int across = -1;
    double worst = 0;
    for (int e = 0; e < 3; ++e) {
      const bool inner = up ? (e == 0 ? i + j <= b - 2 : e == 1 ? i >= 1 : j >= 1) : true;
      const double side = glm::dot(d, glm::cross(c[size_t(e)], c[size_t((e + 1) % 3)]));
      if (inner && side < worst) {
        worst = side;
        across = e;
      }
    }
    if (across < 0) return GridIndex(i, j, up);
    if (up) {
      if (across == 1)
        --i;
      else if (across == 2)
        --j;
    } else {
      if (across == 0)
        ++i;
      else if (across == 1)
        ++j;
    }
    up = !up;
  }
  // The walk did not settle (not seen; a guard against cycling): the best triangle of the face.
  int64_t best = 0;
  double best_score = -std::numeric_limits<double>::max();
  for (int64_t s = 0; s < int64_t(b) * b; ++s) {
    const auto c = GridCorners(face, GridTriangle(s));
    double score = std::numeric_limits<double>::max();
    for (int e = 0; e < 3; ++e) {
      score = std::min(
          score, glm::dot(d, glm::normalize(glm::cross(c[size_t(e)], c[size_t((e + 1) % 3)]))));
    }
    if (score > best_score) {
      best_score = score;
      best = s;
    }
  }
  return best;
}

int64_t DirectionSet::Locate(const glm::dvec3& d) const {
  // The base face whose worst edge test is best: robust for directions on base edges.
  int best = 0;
  double best_score = -std::numeric_limits<double>::max();
  for (int f = 0; f < 20; ++f) {
    const glm::dvec3* n = BaseFaceEdges()[size_t(f)].normal;
    double score = std::min({glm::dot(d, n[0]), glm::dot(d, n[1]), glm::dot(d, n[2])});
    if (score > best_score) {
      best_score = score;
      best = f;
    }
  }
  const int64_t s = LocateInFace(best, d);
  const auto c = GridCorners(best, GridTriangle(s));
  Tri tri{c[0], c[1], c[2]};
  int64_t index = int64_t(best) * grid_ * grid_ + s;
  for (int l = 0; l < levels_; ++l) {
    int k = ChildContaining(tri, d);
    tri = Child(tri, k);
    index = index * 4 + k;
  }
  return index;
}

}  // namespace hogel
