// Isotropic direction sets: the icosahedron with two opposite vertices on +y and -y, each spherical
// triangle split into four by its edge midpoints projected onto the unit sphere, L times
// (seed section 4.3.1): 20 * 4^L near-equal spherical triangles.
//
// One sample per triangle, at its normalised centroid. Why centroids and not vertices: a centroid
// sample owns exactly its triangle (its pencil), so the solid angle of a sample is the exact area of
// that triangle, "the largest solid angle of any DPP sample" (the seed's level rule) is exact, D is
// the seed's 20 * 4^L, and the constant kernel is simply "the triangle that contains the
// direction". Vertex samples would own irregular pentagonal/hexagonal cells instead.
//
// Triangles are numbered in hierarchical order: base face f holds leaves [f * 4^L, (f+1) * 4^L);
// the children of triangle t of level l are 4t .. 4t+3 of level l+1 and its parent is t / 4. Child
// k of (a, b, c) with edge midpoints ab, bc, ca is 0: (a, ab, ca), 1: (ab, b, bc), 2: (ca, bc, c),
// 3: (bc, ca, ab). This order is a space-filling curve over the sphere: consecutive samples are
// neighbours, which keeps 16-ray packets coherent. All triangles are counter-clockwise seen from
// outside. A vertex is always computed as normalize(p + q) of the same two parent vertices, so
// shared vertices are bitwise identical in every triangle that has them.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace hogel {

class DirectionSet {
 public:
  static constexpr int kMaxLevel = 9;

  // Builds level `level` (0..kMaxLevel); throws std::invalid_argument otherwise.
  explicit DirectionSet(int level);

  int Level() const { return level_; }
  int64_t Size() const { return int64_t(samples_.size()); }
  // Sample t: the normalised centroid of triangle t.
  const glm::dvec3& Sample(int64_t t) const { return samples_[size_t(t)]; }
  // Exact solid angle of triangle t, steradians.
  double SolidAngle(int64_t t) const { return solid_angles_[size_t(t)]; }
  double MaxSolidAngle() const { return max_solid_angle_; }
  double MinSolidAngle() const { return min_solid_angle_; }

  // Corners of triangle t of level `level` (default: the set's level), counter-clockwise.
  std::array<glm::dvec3, 3> Corners(int64_t t, int level = -1) const;
  // The leaf triangle containing unit direction d. Directions on an edge or vertex go to one of
  // the triangles sharing it, always the same one (ties resolve to the centre child, then to the
  // lowest base face).
  int64_t Locate(const glm::dvec3& d) const;

  static int64_t TriangleCount(int level) { return int64_t(20) << (2 * level); }
  // The 12 icosahedron vertices and 20 faces (indices into the vertices), counter-clockwise.
  static const std::array<glm::dvec3, 12>& BaseVertices();
  static const std::array<std::array<int, 3>, 20>& BaseFaces();

 private:
  int level_;
  std::vector<glm::dvec3> samples_;
  std::vector<double> solid_angles_;
  double max_solid_angle_ = 0, min_solid_angle_ = 0;
};

// Exact solid angle of the spherical triangle (a, b, c) of unit vectors (Van Oosterom-Strackee).
double SphericalTriangleArea(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);

}  // namespace hogel
