// The scene on Embree: BVH build, coherent 16-wide line tracing and shading. The only file that
// includes Embree. Immutable after construction; Trace16() is thread-safe.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "pipeline/scene.h"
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

  // Where the line through `p` with emitted direction `d` (unit) enters the bounding sphere from
  // the +d side: sets the lane of `packet` (origin, t_far) and returns true, or returns false
  // when the line misses the bounds (README, "Geometry conventions": start where the line enters the scene).
  bool SetLine(const glm::dvec3& p, const glm::dvec3& d, int lane, LinePacket* packet) const;

  // Traces the packet's valid lanes and writes each lane's linear RGB radiance (the background
  // for invalid lanes and misses) and, when `depth` is given, its depth (above).
  void Trace16(const LinePacket& packet, glm::vec3 radiance[16], float depth[16] = nullptr) const;
  // The same lines traced one at a time (rtcIntersect1): the reference for packet tests.
  void Trace1(const LinePacket& packet, glm::vec3 radiance[16], float depth[16] = nullptr) const;

 private:
  struct Embree;
  glm::vec3 Shade(unsigned geom_id, unsigned prim_id, float u, float v, glm::vec3 ng,
                  glm::vec3 view) const;

  SceneDesc scene_;
  std::unique_ptr<Embree> embree_;
  glm::dvec3 bound_center_{0.0};
  double bound_radius_ = 0.0;
  Bounds box_;
  double build_seconds_ = 0.0;
};

// Inline: called once per line by every tracer.
inline bool RayScene::SetLine(const glm::dvec3& p, const glm::dvec3& d, int lane,
                              LinePacket* packet) const {
  // |p + t d - C|^2 = R^2 with |d| = 1: t^2 + 2 b t + c = 0.
  glm::dvec3 pc = p - bound_center_;
  double b = glm::dot(d, pc);
  double c = glm::dot(pc, pc) - bound_radius_ * bound_radius_;
  double disc = b * b - c;
  if (!(disc > 0)) {
    packet->valid[lane] = 0;
    return false;
  }
  double root = std::sqrt(disc);
  double t_enter = -b + root;  // the intersection farthest along +d: where the line enters
  glm::dvec3 o = p + t_enter * d;
  packet->valid[lane] = -1;
  packet->ox[lane] = float(o.x);
  packet->oy[lane] = float(o.y);
  packet->oz[lane] = float(o.z);
  packet->dx[lane] = float(d.x);
  packet->dy[lane] = float(d.y);
  packet->dz[lane] = float(d.z);
  packet->t_far[lane] = float(2.0 * root);
  packet->t_enter[lane] = float(t_enter);
  return true;
}

}  // namespace hogel
