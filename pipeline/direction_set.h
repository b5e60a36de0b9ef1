// Isotropic direction sets: geodesic subdivisions of the icosahedron (two opposite vertices on +y
// and -y) at any frequency n = 1 .. kMaxFrequency, each base face's edges cut into n parts:
// 20 * n^2 near-equal spherical triangles.
//
// Construction, for n = b * 2^k with b odd:
//  * each base face is first cut into a b x b triangular grid. Its vertices lie on the sphere at
//    equal arcs along the face's edges; an inner vertex with barycentric weights (i, j, l) / b is
//    the normalised mean of three constructions, one per corner R: on the arcs from R towards the
//    other two corners at the fraction of the way the weights give, the point between them at
//    equal arc. This is more even than projecting a flat grid: at b = 31 the largest triangle is
//    1.04 times the mean, against 1.21 for the flat projection and for midpoint subdivision.
//  * each of those triangles is then split into four by its edge midpoints projected onto the
//    sphere, k times (seed section 4.3.1). n = 2^L (b = 1) is exactly the seed's level L.
//
// One sample per triangle, at its normalised centroid. Why centroids and not vertices: a centroid
// sample owns exactly its triangle (its pencil), so the solid angle of a sample is the exact area
// of that triangle, "the largest solid angle of any DPP sample" (the seed's rule) is exact, and the
// constant kernel is simply "the triangle that contains the direction". Vertex samples would own
// irregular pentagonal/hexagonal cells instead.
//
// Triangles are numbered in hierarchical order: base face f holds grid triangles
// [f * b^2, (f+1) * b^2), each of which holds 4^k leaves, so leaf t lies in grid triangle t / 4^k.
// Grid triangles run in bands of four rows from the face's third corner towards its first, each
// band column by column (direction_set.cpp says exactly how), so that 16 consecutive ones cover
// about 4 x 4 grid cells. Below them, the children of
// triangle t are 4t .. 4t+3 and its parent is t / 4. Child c of (a, b, c) with edge midpoints ab,
// bc, ca is 0: (a, ab, ca), 1: (ab, b, bc), 2: (ca, bc, c), 3: (bc, ca, ab). This order is a
// space-filling curve over the sphere: consecutive samples are neighbours, which keeps 16-ray
// packets coherent. All triangles are counter-clockwise seen from outside. Every vertex is
// computed once in one way (vertices on a base edge from that edge's two ends in a fixed order,
// midpoints as normalize(p + q) of the same two parents), so a vertex shared by several triangles
// is bitwise the same in all of them.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "common/geodesic.h"

namespace hogel {

class DirectionSet {
 public:
  static constexpr int kMaxLevel = kMaxDppLevel;
  static constexpr int kMaxFrequency = kMaxDppFrequency;

  // Frequency n, 1 .. kMaxFrequency; throws std::invalid_argument otherwise.
  static DirectionSet AtFrequency(int frequency);
  // The seed's level L (0 .. kMaxLevel): frequency 2^L.
  static DirectionSet AtLevel(int level);

  int Frequency() const { return frequency_; }
  // n = GridFrequency() * 2^Levels(), the grid frequency odd.
  int GridFrequency() const { return grid_; }
  int Levels() const { return levels_; }
  int64_t Size() const { return int64_t(samples_.size()); }
  // Sample t: the normalised centroid of triangle t.
  const glm::dvec3& Sample(int64_t t) const { return samples_[size_t(t)]; }
  // Exact solid angle of triangle t, steradians.
  double SolidAngle(int64_t t) const { return solid_angles_[size_t(t)]; }
  double MaxSolidAngle() const { return max_solid_angle_; }
  double MinSolidAngle() const { return min_solid_angle_; }

  // Corners of triangle t of hierarchy level `level` (0 = the grid triangles .. Levels(); default:
  // the leaves), counter-clockwise.
  std::array<glm::dvec3, 3> Corners(int64_t t, int level = -1) const;
  // The leaf triangle containing unit direction d. Directions on an edge or vertex go to one of
  // the triangles sharing it, always the same one.
  int64_t Locate(const glm::dvec3& d) const;

  static int64_t TriangleCount(int frequency) { return DppTriangleCount(frequency); }
  // log2(n) when n is a power of two (the seed's level), else -1.
  static constexpr int LevelOf(int frequency) { return DppLevelOf(frequency); }
  // The largest sample solid angle at frequency n, computed on one base face (the 20 are
  // congruent); memoised, thread-safe.
  static double FrequencyMaxSolidAngle(int frequency);
  // The 12 icosahedron vertices and 20 faces (indices into the vertices), counter-clockwise.
  static const std::array<glm::dvec3, 12>& BaseVertices();
  static const std::array<std::array<int, 3>, 20>& BaseFaces();

 private:
  explicit DirectionSet(int frequency);
  struct GridTri {
    int i, j;
    bool up;
  };
  GridTri GridTriangle(int64_t s) const;  // grid triangle s of a face (0 .. b^2 - 1)
  int64_t GridIndex(int i, int j, bool up) const;
  std::array<glm::dvec3, 3> GridCorners(int face, const GridTri& g) const;
  const glm::dvec3& GridVertex(int face, int i, int j) const;
  int64_t LocateInFace(int face, const glm::dvec3& d) const;

  int frequency_, grid_ = 1, levels_ = 0;
  std::vector<glm::dvec3> grid_vertices_;  // per face, (b+1)(b+2)/2, by (i, j)
  std::vector<GridTri> grid_order_;        // a face's grid triangles in index order
  std::vector<int64_t> grid_rank_;         // and back: (i * b + j) * 2 + (up ? 0 : 1) -> index
  std::vector<glm::dvec3> samples_;
  std::vector<double> solid_angles_;
  double max_solid_angle_ = 0, min_solid_angle_ = 0;
};

// Exact solid angle of the spherical triangle (a, b, c) of unit vectors (Van Oosterom-Strackee).
double SphericalTriangleArea(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);

}  // namespace hogel
