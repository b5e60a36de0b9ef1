#include "pipeline/ray_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

#include "common/error.h"
#include "common/stats.h"

namespace hogel {

struct RayScene::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Embree geometry id -> index into scene_.meshes, or -1 for the one sphere geometry.
  std::vector<int> mesh_of_geometry;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void ThrowIfEmbreeError(RTCDevice device, const char* what) {
  RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) {
    throw RuntimeError(std::string("Embree failed to ") + what + " (error code " +
                       std::to_string(int(e)) + ")");
  }
}

glm::vec3 SampleTexture(const ImageF& tex, glm::vec2 uv) {
  // Bilinear, repeating; v = 0 is the bottom row of the image (OpenGL/glTF-after-Assimp convention).
  float x = (uv.x - std::floor(uv.x)) * tex.width - 0.5f;
  float y = (1.0f - (uv.y - std::floor(uv.y))) * tex.height - 0.5f;
  int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  float fx = x - x0, fy = y - y0;
  auto texel = [&](int xi, int yi) {
    xi = ((xi % tex.width) + tex.width) % tex.width;
    yi = ((yi % tex.height) + tex.height) % tex.height;
    const float* p = tex.Pixel(xi, yi);
    return glm::vec3(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * texel(x0, y0) + fx * texel(x0 + 1, y0)) +
         fy * ((1 - fx) * texel(x0, y0 + 1) + fx * texel(x0 + 1, y0 + 1));
}

}  // namespace

double MaxLineDepth(const Bounds& box, const HogelGrid& grid) {
  if (box.Empty()) return 0;
  double best = 0;
  for (int gc : {0, grid.nx - 1}) {
    for (int gr : {0, grid.ny - 1}) {
      const glm::dvec3 p = grid.Center(gc, gr);
      for (int k = 0; k < 8; ++k) {
        const glm::dvec3 corner{k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y,
                                k & 4 ? box.hi.z : box.lo.z};
        best = std::max(best, glm::length(corner - p));
      }
    }
  }
  return best;
}

RayScene::RayScene(SceneDesc scene) : scene_(std::move(scene)), embree_(std::make_unique<Embree>()) {
  Stopwatch watch;
  embree_->device = rtcNewDevice(nullptr);
  if (!embree_->device) throw RuntimeError("Embree: cannot create a device");
  RTCDevice device = embree_->device;
  embree_->scene = rtcNewScene(device);
  const bool big = TriangleCount(scene_) > 2'000'000;
  rtcSetSceneBuildQuality(embree_->scene, big ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH);
  for (size_t m = 0; m < scene_.meshes.size(); ++m) {
    const Mesh& mesh = scene_.meshes[m];
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.indices.size() / 3));
    ThrowIfEmbreeError(device, "allocate a triangle buffer");
    std::copy_n(&mesh.positions[0].x, 3 * mesh.positions.size(), v);
    std::copy(mesh.indices.begin(), mesh.indices.end(), idx);
    rtcCommitGeometry(g);
    unsigned id = rtcAttachGeometry(embree_->scene, g);
    rtcReleaseGeometry(g);
    embree_->mesh_of_geometry.resize(id + 1, -1);
    embree_->mesh_of_geometry[id] = int(m);
  }
  if (!scene_.spheres.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), scene_.spheres.size()));
    ThrowIfEmbreeError(device, "allocate a sphere buffer");
    for (size_t i = 0; i < scene_.spheres.size(); ++i) {
      const Sphere& s = scene_.spheres[i];
      v[4 * i + 0] = s.center.x;
      v[4 * i + 1] = s.center.y;
      v[4 * i + 2] = s.center.z;
      v[4 * i + 3] = s.radius;
    }
    rtcCommitGeometry(g);
    unsigned id = rtcAttachGeometry(embree_->scene, g);
    rtcReleaseGeometry(g);
    embree_->mesh_of_geometry.resize(id + 1, -1);
  }
  rtcCommitScene(embree_->scene);
  ThrowIfEmbreeError(device, "build the BVH");
  Bounds b = SceneBounds(scene_);
  box_ = b;
  bound_center_ = 0.5 * (b.lo + b.hi);
  double half_diagonal = 0.5 * glm::length(b.hi - b.lo);
  bound_radius_ = half_diagonal * (1.0 + 1e-4) + 1e-3;
  build_seconds_ = watch.Seconds();
}

RayScene::~RayScene() = default;

glm::vec3 RayScene::Shade(unsigned geom_id, unsigned prim_id, float u, float v, glm::vec3 ng,
                          glm::vec3 view) const {
  int mesh_index = embree_->mesh_of_geometry[geom_id];
  const Material* mat;
  glm::vec3 n = ng;
  glm::vec2 uv(0.0f);
  if (mesh_index >= 0) {
    const Mesh& mesh = scene_.meshes[mesh_index];
    mat = &scene_.materials[mesh.material];
    const uint32_t* tri = &mesh.indices[3 * size_t(prim_id)];
    float w = 1.0f - u - v;
    if (!mesh.normals.empty()) {
      n = w * mesh.normals[tri[0]] + u * mesh.normals[tri[1]] + v * mesh.normals[tri[2]];
      if (glm::dot(n, ng) < 0) n = -n;  // keep shading normals on the geometric side
    }
    if (!mesh.uvs.empty()) uv = w * mesh.uvs[tri[0]] + u * mesh.uvs[tri[1]] + v * mesh.uvs[tri[2]];
  } else {
    mat = &scene_.materials[scene_.spheres[prim_id].material];
  }
  float len = glm::length(n);
  n = len > 0 ? n / len : view;
  if (glm::dot(n, view) < 0) n = -n;  // two-sided: light the side the viewer sees
  glm::vec3 albedo = mat->base_color;
  if (mat->texture >= 0) albedo *= SampleTexture(scene_.textures[mat->texture], uv);
  glm::vec3 color = albedo * scene_.ambient;
  for (const Light& light : scene_.lights) {
    float n_dot_l = glm::dot(n, light.direction);
    if (n_dot_l <= 0) continue;
    glm::vec3 radiance = light.color * light.intensity;
    color += albedo * radiance * n_dot_l;
    if (mat->specular > 0) {
      glm::vec3 h = glm::normalize(light.direction + view);
      color += radiance * mat->specular * std::pow(std::max(0.0f, glm::dot(n, h)), mat->shininess);
    }
  }
  return color;
}

void RayScene::Trace16(const LinePacket& packet, glm::vec3 radiance[16], float depth[16]) const {
  alignas(64) RTCRayHit16 rh;
  for (int k = 0; k < 16; ++k) {
    rh.ray.org_x[k] = packet.ox[k];
    rh.ray.org_y[k] = packet.oy[k];
    rh.ray.org_z[k] = packet.oz[k];
    rh.ray.dir_x[k] = -packet.dx[k];
    rh.ray.dir_y[k] = -packet.dy[k];
    rh.ray.dir_z[k] = -packet.dz[k];
    rh.ray.tnear[k] = 0.0f;
    rh.ray.tfar[k] = packet.valid[k] ? packet.t_far[k] : -1.0f;
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = unsigned(k);
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(packet.valid, embree_->scene, &context, &rh);
  for (int k = 0; k < 16; ++k) {
    if (!packet.valid[k] || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
      radiance[k] = scene_.background;
      if (depth) depth[k] = kBackgroundDepth;
      continue;
    }
    if (depth) depth[k] = rh.ray.tfar[k] - packet.t_enter[k];
    glm::vec3 view(packet.dx[k], packet.dy[k], packet.dz[k]);
    radiance[k] = Shade(rh.hit.geomID[k], rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k],
                        glm::vec3(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]), view);
  }
}

void RayScene::Trace1(const LinePacket& packet, glm::vec3 radiance[16], float depth[16]) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (int k = 0; k < 16; ++k) {
    radiance[k] = scene_.background;
    if (depth) depth[k] = kBackgroundDepth;
    if (!packet.valid[k]) continue;
    RTCRayHit rh{};
    rh.ray.org_x = packet.ox[k];
    rh.ray.org_y = packet.oy[k];
    rh.ray.org_z = packet.oz[k];
    rh.ray.dir_x = -packet.dx[k];
    rh.ray.dir_y = -packet.dy[k];
    rh.ray.dir_z = -packet.dz[k];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = packet.t_far[k];
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(embree_->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    if (depth) depth[k] = rh.ray.tfar - packet.t_enter[k];
    glm::vec3 view(packet.dx[k], packet.dy[k], packet.dz[k]);
    radiance[k] = Shade(rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v,
                        glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), view);
  }
}

}  // namespace hogel
