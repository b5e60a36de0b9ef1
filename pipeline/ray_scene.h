// The scene on Embree: BVH build, coherent 16-wide line tracing and shading. The only file that
// includes Embree. Immutable after construction; Trace16() is thread-safe.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "scene/scene.h"
#include "printers/geometry.h"

namespace hogel {

// Up to 16 lines to trace together. Lane k is traced when valid[k] != 0: from origin o[k] along
// direction -d[k] (toward the plate) up to t_far[k]; d[k] is the emitted direction (toward the
// viewer), a unit vector.
struct LinePacket {
  alignas(64) int valid[16];
  alignas(64) float ox[16], oy[16], oz[16];
  alignas(64) float dx[16], dy[16], dz[16];
  alignas(64) float t_far[16];
  alignas(64) float t_enter[16];  // distance from the line's point (the hogel centre) to the origin
};

// The emitted directions (unit vectors) of up to 16 lines, one per lane, in float: the form every
// tracer sets its lines up in, so that a packet's set-up is a few vector instructions.
struct LaneDirs {
  alignas(64) float x[16], y[16], z[16];
  void Set(int k, const glm::vec3& d) {
    x[k] = d.x;
    y[k] = d.y;
    z[k] = d.z;
  }
  void Set(int k, const glm::dvec3& d) { Set(k, glm::vec3(d)); }
};

// Depth of a sample: the distance along its line from the line's point on the plate to the surface
// it met, measured into the scene (toward -d): positive behind the plate, negative in front of
// it, +infinity for the background. The hit point is p - depth * d, its z is -depth * d.z.
inline constexpr float kBackgroundDepth = std::numeric_limits<float>::infinity();
// The largest |depth| any line from a hogel centre of `grid` can have into `box`: the largest
// distance from a corner of the grid's centres to a corner of the box (0 for an empty box).
double MaxLineDepth(const Bounds& box, const HogelGrid& grid);

class RayScene {
 public:
  // Builds the BVH; throws RuntimeError if Embree fails. `scene` must pass ValidateScene().
  explicit RayScene(SceneDesc scene);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // A sphere enclosing all geometry (slightly enlarged): lines that miss it are background.
  glm::dvec3 BoundCenter() const { return bound_center_; }
  double BoundRadius() const { return bound_radius_; }
  // The axis-aligned box of all geometry.
  const Bounds& Box() const { return box_; }
  const glm::vec3& Background() const { return scene_.background; }
  double BuildSeconds() const { return build_seconds_; }
  int64_t Triangles() const { return TriangleCount(scene_); }
  const SceneDesc& Desc() const { return scene_; }

  // Sets up lanes [0, lanes) of `packet` (the others invalid): lane k is the line through `p`
  // (one point for all lanes) or points[k] (one per lane) with emitted direction dirs[k]. Each
  // starts where it enters the bounding sphere from the +d side (README, "Geometry conventions":
  // start where the line enters the scene) and is invalid when it misses the sphere. Returns the
  // number of valid lanes. Float arithmetic over the 16 lanes; the point's offset from the
  // sphere's centre in double.
  int SetLines(const glm::dvec3& p, const LaneDirs& dirs, int lanes, LinePacket* packet) const;
  int SetLines(const glm::dvec3* points, const LaneDirs& dirs, int lanes, LinePacket* packet) const;

  // Traces the packet's valid lanes and writes each lane's linear RGB radiance (the background
  // for invalid lanes and misses) and, when `depth` is given, its depth (above). Returns the
  // number of lanes that met a surface.
  int Trace16(const LinePacket& packet, glm::vec3 radiance[16], float depth[16] = nullptr) const;
  // The same lines traced one at a time (rtcIntersect1): the reference for packet tests.
  void Trace1(const LinePacket& packet, glm::vec3 radiance[16], float depth[16] = nullptr) const;

 private:
  struct Embree;
  struct HitLanes;
  // Adds one hit (Embree's ids, barycentrics and geometric normal; the emitted direction; its
  // packet lane) to `hits`.
  void GatherHit(unsigned geom_id, unsigned prim_id, float u, float v, glm::vec3 ng, glm::vec3 view,
                 int lane, HitLanes* hits) const;
  // Blinn-Phong with ambient, two-sided, for every gathered hit: radiance[lane] of each.
  void ShadeHits(HitLanes* hits, glm::vec3 radiance[16]) const;

  SceneDesc scene_;
  std::unique_ptr<Embree> embree_;
  glm::dvec3 bound_center_{0.0};
  double bound_radius_ = 0.0;
  Bounds box_;
  double build_seconds_ = 0.0;
};

namespace ray_scene_detail {

// Lane k of the packet from its offset (qx, qy, qz)[k] = point - sphere centre, the point itself
// (px, py, pz)[k] and its direction. The entry distance t solves |q + t d|^2 = R^2 with |d| = 1;
// the discriminant is R^2 - |q - (q.d) d|^2 (the squared distance of the line from the centre
// subtracted: no cancellation between two large squares far from the sphere).
// kStride 0: one point for all lanes, 1: one per lane.
template <int kStride>
inline int SetLanes(const float* qx, const float* qy, const float* qz, const float* px,
                    const float* py, const float* pz, const LaneDirs& d, int lanes, float r2,
                    LinePacket* packet) {
  int valid = 0;
  for (int k = 0; k < 16; ++k) {
    const int i = k * kStride;
    const float b = d.x[k] * qx[i] + d.y[k] * qy[i] + d.z[k] * qz[i];
    const float ex = qx[i] - b * d.x[k], ey = qy[i] - b * d.y[k], ez = qz[i] - b * d.z[k];
    const float disc = r2 - (ex * ex + ey * ey + ez * ez);
    // Branch-free, so that the loop vectorises (GCC turns a clamp before the square root into a
    // branch it cannot if-convert): a missed lane gets valid 0 and values nobody reads.
    const int in = int(k < lanes) & int(disc > 0.0f);
    const float root = std::sqrt(std::fabs(disc));
    const float t_enter = root - b;  // the intersection farthest along +d: where the line enters
    packet->valid[k] = -in;
    packet->ox[k] = px[i] + t_enter * d.x[k];
    packet->oy[k] = py[i] + t_enter * d.y[k];
    packet->oz[k] = pz[i] + t_enter * d.z[k];
    packet->dx[k] = d.x[k];
    packet->dy[k] = d.y[k];
    packet->dz[k] = d.z[k];
    packet->t_far[k] = 2.0f * root;
    packet->t_enter[k] = t_enter;
    valid += in;
  }
  return valid;
}

}  // namespace ray_scene_detail

// Inline: called once per packet by every tracer.
inline int RayScene::SetLines(const glm::dvec3& p, const LaneDirs& dirs, int lanes,
                              LinePacket* packet) const {
  const glm::dvec3 q = p - bound_center_;
  const float qx = float(q.x), qy = float(q.y), qz = float(q.z);
  const float px = float(p.x), py = float(p.y), pz = float(p.z);
  return ray_scene_detail::SetLanes<0>(&qx, &qy, &qz, &px, &py, &pz, dirs, lanes,
                                       float(bound_radius_ * bound_radius_), packet);
}

inline int RayScene::SetLines(const glm::dvec3* points, const LaneDirs& dirs, int lanes,
                              LinePacket* packet) const {
  alignas(64) float qx[16] = {}, qy[16] = {}, qz[16] = {}, px[16] = {}, py[16] = {}, pz[16] = {};
  for (int k = 0; k < lanes; ++k) {
    const glm::dvec3 q = points[k] - bound_center_;
    qx[k] = float(q.x);
    qy[k] = float(q.y);
    qz[k] = float(q.z);
    px[k] = float(points[k].x);
    py[k] = float(points[k].y);
    pz[k] = float(points[k].z);
  }
  return ray_scene_detail::SetLanes<1>(qx, qy, qz, px, py, pz, dirs, lanes,
                                       float(bound_radius_ * bound_radius_), packet);
}

}  // namespace hogel
