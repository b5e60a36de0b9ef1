#include "pipeline/direction_set.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "common/parallel.h"

namespace hogel {
namespace {

glm::dvec3 Mid(const glm::dvec3& p, const glm::dvec3& q) { return glm::normalize(p + q); }

struct Tri {
  glm::dvec3 a, b, c;
};

Tri Child(const Tri& t, int k) {
  const glm::dvec3 ab = Mid(t.a, t.b), bc = Mid(t.b, t.c), ca = Mid(t.c, t.a);
  switch (k) {
    case 0: return {t.a, ab, ca};
    case 1: return {ab, t.b, bc};
    case 2: return {ca, bc, t.c};
    default: return {bc, ca, ab};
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

void Leaves(const Tri& t, int levels_left, glm::dvec3** sample, double** area) {
  if (levels_left == 0) {
    *(*sample)++ = glm::normalize(t.a + t.b + t.c);
    *(*area)++ = SphericalTriangleArea(t.a, t.b, t.c);
    return;
  }
  for (int k = 0; k < 4; ++k) Leaves(Child(t, k), levels_left - 1, sample, area);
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

DirectionSet::DirectionSet(int level) : level_(level) {
  if (level < 0 || level > kMaxLevel) {
    throw std::invalid_argument("DPP level " + std::to_string(level) + " is outside 0.." +
                                std::to_string(kMaxLevel));
  }
  const int64_t per_face = int64_t(1) << (2 * level);
  samples_.resize(size_t(20 * per_face));
  solid_angles_.resize(samples_.size());
  ParallelFor(20, 1, [&](size_t begin, size_t end, int) {
    for (size_t f = begin; f < end; ++f) {
      glm::dvec3* s = &samples_[f * per_face];
      double* a = &solid_angles_[f * per_face];
      Leaves(BaseTri(int(f)), level, &s, &a);
    }
  });
  max_solid_angle_ = 0;
  min_solid_angle_ = std::numeric_limits<double>::max();
  for (double a : solid_angles_) {
    max_solid_angle_ = std::max(max_solid_angle_, a);
    min_solid_angle_ = std::min(min_solid_angle_, a);
  }
}

std::array<glm::dvec3, 3> DirectionSet::Corners(int64_t t, int level) const {
  if (level < 0) level = level_;
  Tri tri = BaseTri(int(t >> (2 * level)));
  for (int l = level - 1; l >= 0; --l) tri = Child(tri, int((t >> (2 * l)) & 3));
  return {tri.a, tri.b, tri.c};
}

int64_t DirectionSet::Locate(const glm::dvec3& d) const {
  // The base face whose worst edge test is best: robust for directions on base edges.
  int best = 0;
  double best_score = -std::numeric_limits<double>::max();
  for (int f = 0; f < 20; ++f) {
    Tri t = BaseTri(f);
    double score = std::min({glm::dot(d, glm::normalize(glm::cross(t.a, t.b))),
                             glm::dot(d, glm::normalize(glm::cross(t.b, t.c))),
                             glm::dot(d, glm::normalize(glm::cross(t.c, t.a)))});
    if (score > best_score) {
      best_score = score;
      best = f;
    }
  }
  Tri tri = BaseTri(best);
  int64_t index = best;
  for (int l = 0; l < level_; ++l) {
    int k = ChildContaining(tri, d);
    tri = Child(tri, k);
    index = index * 4 + k;
  }
  return index;
}

}  // namespace hogel
