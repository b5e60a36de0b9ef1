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
  // Bilinear, repeating; v = 0 is the bottom row of the image (OpenGL/glTF-after-Assimp
  // convention).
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

// The Blinn-Phong highlight base[i]^exponent[i] of n entries. std::pow, not a faster
// approximation: one that let this loop vectorise was measured as no gain within noise.
void HighlightPow(const float* base, const float* exponent, int n, float* out) {
  for (int i = 0; i < n; ++i) out[i] = std::pow(base[i], exponent[i]);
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

RayScene::RayScene(SceneDesc scene)
    : scene_(std::move(scene)), embree_(std::make_unique<Embree>()) {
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
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                mesh.indices.size() / 3));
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

// The hits of one packet, one per entry, as structures of arrays: what shading needs after
// Embree, gathered hit by hit (meshes, materials and textures are looked up there) so that the
// lighting runs over all of them in vector form.
struct RayScene::HitLanes {
  int count = 0;
  int lane[16];                              // the packet lane of each hit
  alignas(64) float nx[16], ny[16], nz[16];  // shading normal, unnormalised, on the geometric side
  alignas(64) float vx[16], vy[16], vz[16];  // the emitted direction: toward the viewer
  alignas(64) float ar[16], ag[16], ab[16];  // albedo
  alignas(64) float specular[16], shininess[16];
};

void RayScene::GatherHit(unsigned geom_id, unsigned prim_id, float u, float v, glm::vec3 ng,
                         glm::vec3 view, int lane, HitLanes* hits) const {
  const int mesh_index = embree_->mesh_of_geometry[geom_id];
  const Material* mat;
  glm::vec3 n = ng;
  glm::vec2 uv(0.0f);
  if (mesh_index >= 0) {
    const Mesh& mesh = scene_.meshes[mesh_index];
    mat = &scene_.materials[mesh.material];
    const uint32_t* tri = &mesh.indices[3 * size_t(prim_id)];
    const float w = 1.0f - u - v;
    if (!mesh.normals.empty()) {
      n = w * mesh.normals[tri[0]] + u * mesh.normals[tri[1]] + v * mesh.normals[tri[2]];
      if (glm::dot(n, ng) < 0) n = -n;  // keep shading normals on the geometric side
    }
    if (!mesh.uvs.empty()) uv = w * mesh.uvs[tri[0]] + u * mesh.uvs[tri[1]] + v * mesh.uvs[tri[2]];
  } else {
    mat = &scene_.materials[scene_.spheres[prim_id].material];
  }
  glm::vec3 albedo = mat->base_color;
  if (mat->texture >= 0) albedo *= SampleTexture(scene_.textures[mat->texture], uv);
  const int i = hits->count++;
  hits->lane[i] = lane;
  hits->nx[i] = n.x, hits->ny[i] = n.y, hits->nz[i] = n.z;
  hits->vx[i] = view.x, hits->vy[i] = view.y, hits->vz[i] = view.z;
  hits->ar[i] = albedo.r, hits->ag[i] = albedo.g, hits->ab[i] = albedo.b;
  hits->specular[i] = mat->specular;
  hits->shininess[i] = mat->shininess;
}

void RayScene::ShadeHits(HitLanes* hits, glm::vec3 radiance[16]) const {
  // The loops run over `count` rounded up to a multiple of 4 (the vector width); the entries past
  // `count` get harmless values and are computed and dropped. No loop has a branch, so the
  // compiler turns each into vector code (this file is built with -fno-trapping-math so that it
  // may evaluate both sides of a select). The arithmetic is glm's, in glm's order (normalize is
  // v * (1 / sqrt(dot(v, v))), dot sums x, y and z in that order), so each hit gets exactly what
  // a hit-by-hit glm form gives it.
  const int n = (hits->count + 3) & ~3;
  for (int i = hits->count; i < n; ++i) {
    hits->nx[i] = hits->ny[i] = hits->vx[i] = hits->vy[i] = 0.0f;
    hits->nz[i] = hits->vz[i] = 1.0f;
    hits->ar[i] = hits->ag[i] = hits->ab[i] = hits->specular[i] = 0.0f;
    hits->shininess[i] = 1.0f;
  }
  alignas(64) float nx[16], ny[16], nz[16], cr[16], cg[16], cb[16];
  for (int i = 0; i < n; ++i) {
    const float len = std::sqrt(hits->nx[i] * hits->nx[i] + hits->ny[i] * hits->ny[i] +
                                hits->nz[i] * hits->nz[i]);
    // Every value is computed and then selected (no arithmetic under a condition), so that the
    // compiler may if-convert the loop.
    const float safe = len > 0 ? len : 1.0f;
    const float qx = hits->nx[i] / safe, qy = hits->ny[i] / safe, qz = hits->nz[i] / safe;
    const float x = len > 0 ? qx : hits->vx[i];
    const float y = len > 0 ? qy : hits->vy[i];
    const float z = len > 0 ? qz : hits->vz[i];
    // Two-sided: light the side the viewer sees.
    const bool back = x * hits->vx[i] + y * hits->vy[i] + z * hits->vz[i] < 0;
    nx[i] = back ? -x : x;
    ny[i] = back ? -y : y;
    nz[i] = back ? -z : z;
    cr[i] = hits->ar[i] * scene_.ambient;
    cg[i] = hits->ag[i] * scene_.ambient;
    cb[i] = hits->ab[i] * scene_.ambient;
  }
  for (const Light& light : scene_.lights) {
    const glm::vec3 l = light.direction;
    const glm::vec3 rad = light.color * light.intensity;
    alignas(64) float n_dot_l[16], base[16], highlight[16];
    for (int i = 0; i < n; ++i) {
      const float d = nx[i] * l.x + ny[i] * l.y + nz[i] * l.z;
      n_dot_l[i] = d;
      const bool lit = d > 0;
      const float dr = hits->ar[i] * rad.r * d, dg = hits->ag[i] * rad.g * d,
                  db = hits->ab[i] * rad.b * d;
      cr[i] += lit ? dr : 0.0f;
      cg[i] += lit ? dg : 0.0f;
      cb[i] += lit ? db : 0.0f;
    }
    for (int i = 0; i < n; ++i) {
      const float hx = l.x + hits->vx[i], hy = l.y + hits->vy[i], hz = l.z + hits->vz[i];
      const float inv = 1.0f / std::sqrt(hx * hx + hy * hy + hz * hz);
      const float n_dot_h = nx[i] * (hx * inv) + ny[i] * (hy * inv) + nz[i] * (hz * inv);
      base[i] = n_dot_h > 0 ? n_dot_h : 0.0f;  // std::max(0, n_dot_h), NaN to 0 alike
    }
    HighlightPow(base, hits->shininess, n, highlight);
    for (int i = 0; i < n; ++i) {
      const bool on = (n_dot_l[i] > 0) & (hits->specular[i] > 0);
      const float sr = rad.r * hits->specular[i] * highlight[i],
                  sg = rad.g * hits->specular[i] * highlight[i],
                  sb = rad.b * hits->specular[i] * highlight[i];
      cr[i] += on ? sr : 0.0f;
      cg[i] += on ? sg : 0.0f;
      cb[i] += on ? sb : 0.0f;
    }
  }
  for (int i = 0; i < hits->count; ++i) radiance[hits->lane[i]] = glm::vec3(cr[i], cg[i], cb[i]);
}

int RayScene::Trace16(const LinePacket& packet, glm::vec3 radiance[16], float depth[16]) const {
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
  // Shading reads each hit's three vertex indices, then their normals and UVs: scattered reads
  // that miss the cache on large meshes. Asking for every hit's indices first lets the misses
  // overlap instead of waiting for them hit by hit.
  for (int k = 0; k < 16; ++k) {
    if (!packet.valid[k] || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
    const int m = embree_->mesh_of_geometry[rh.hit.geomID[k]];
    if (m >= 0) __builtin_prefetch(&scene_.meshes[m].indices[3 * size_t(rh.hit.primID[k])]);
  }
  HitLanes hits;
  for (int k = 0; k < 16; ++k) {
    if (!packet.valid[k] || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
      radiance[k] = scene_.background;
      if (depth) depth[k] = kBackgroundDepth;
      continue;
    }
    if (depth) depth[k] = rh.ray.tfar[k] - packet.t_enter[k];
    GatherHit(rh.hit.geomID[k], rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k],
              glm::vec3(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]),
              glm::vec3(packet.dx[k], packet.dy[k], packet.dz[k]), k, &hits);
  }
  if (hits.count > 0) ShadeHits(&hits, radiance);
  return hits.count;
}

void RayScene::Trace1(const LinePacket& packet, glm::vec3 radiance[16], float depth[16]) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  HitLanes hits;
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
    GatherHit(rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v,
              glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z),
              glm::vec3(packet.dx[k], packet.dy[k], packet.dz[k]), k, &hits);
  }
  if (hits.count > 0) ShadeHits(&hits, radiance);
}

}  // namespace hogel
