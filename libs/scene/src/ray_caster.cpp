#include "nbv/scene/ray_caster.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "nbv/core/parallel.hpp"

namespace nbv::scene {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {
[[noreturn]] void embreeFailure(RTCDevice device, const char* what) {
  const RTCError e = device ? rtcGetDeviceError(device) : rtcGetDeviceError(nullptr);
  throw std::runtime_error(std::string("Embree: ") + what + " failed (error " + std::to_string(e) + ")");
}

constexpr int kPacket = 16;
}  // namespace

RayCaster::RayCaster(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  // One device per caster: casters never share Embree state, so their lifetimes are independent.
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) embreeFailure(nullptr, "rtcNewDevice");
  impl_->scene = rtcNewScene(impl_->device);
  // ROBUST avoids cracks between adjacent triangles, which would leak rays through closed walls.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (const TriangleMesh& m : scene.meshes) {
    if (m.triangles.empty()) continue;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.vertices_W.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), m.triangles.size()));
    if (!v || !t) embreeFailure(impl_->device, "rtcSetNewGeometryBuffer");
    for (std::size_t i = 0; i < m.vertices_W.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices_W[i][k];
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int idx = m.triangles[i][k];
        if (idx < 0 || static_cast<std::size_t>(idx) >= m.vertices_W.size()) {
          rtcReleaseGeometry(g);
          throw std::logic_error("RayCaster: mesh '" + m.name + "' triangle " + std::to_string(i) +
                                 " has vertex index " + std::to_string(idx) + " out of range");
        }
        t[3 * i + k] = static_cast<unsigned>(idx);
      }
    rtcCommitGeometry(g);
    rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE) embreeFailure(impl_->device, "rtcCommitScene");
}

RayCaster::~RayCaster() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

std::optional<double> RayCaster::castRay(const Vec3& origin_W, const Vec3& dir_W, double t_min,
                                         double t_max) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin_W.x());
  rh.ray.org_y = static_cast<float>(origin_W.y());
  rh.ray.org_z = static_cast<float>(origin_W.z());
  rh.ray.dir_x = static_cast<float>(dir_W.x());
  rh.ray.dir_y = static_cast<float>(dir_W.y());
  rh.ray.dir_z = static_cast<float>(dir_W.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = static_cast<float>(t_max);
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return static_cast<double>(rh.ray.tfar);
}

void RayCaster::castRays(const Vec3& origin_W, const std::vector<Vec3f>& dirs_W, double t_min,
                         double t_max, std::vector<float>& t_hit, unsigned threads) const {
  const std::size_t n = dirs_W.size();
  t_hit.assign(n, std::numeric_limits<float>::infinity());
  const std::size_t packets = (n + kPacket - 1) / kPacket;
  // Chunks of packets per task: large enough to amortise scheduling, small enough to balance.
  constexpr std::size_t kPacketsPerTask = 32;
  const std::size_t tasks = (packets + kPacketsPerTask - 1) / kPacketsPerTask;
  const float ox = static_cast<float>(origin_W.x()), oy = static_cast<float>(origin_W.y()),
              oz = static_cast<float>(origin_W.z());
  const float tn = static_cast<float>(t_min), tf = static_cast<float>(t_max);
  RTCScene scene = impl_->scene;
  parallelFor(tasks, threads, [&](std::size_t task) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    // Rays of one camera share the origin and neighbouring directions.
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const std::size_t p_end = std::min(packets, (task + 1) * kPacketsPerTask);
    for (std::size_t p = task * kPacketsPerTask; p < p_end; ++p) {
      alignas(64) int valid[kPacket];
      alignas(64) RTCRayHit16 rh;
      const std::size_t base = p * kPacket;
      for (int k = 0; k < kPacket; ++k) {
        const std::size_t i = base + k;
        valid[k] = i < n ? -1 : 0;
        const Vec3f d = i < n ? dirs_W[i] : Vec3f(0, 0, 1);
        rh.ray.org_x[k] = ox;
        rh.ray.org_y[k] = oy;
        rh.ray.org_z[k] = oz;
        rh.ray.dir_x[k] = d.x();
        rh.ray.dir_y[k] = d.y();
        rh.ray.dir_z[k] = d.z();
        rh.ray.tnear[k] = tn;
        rh.ray.tfar[k] = tf;
        rh.ray.time[k] = 0;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = static_cast<unsigned>(k);
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &ctx, &rh);
      for (int k = 0; k < kPacket; ++k) {
        const std::size_t i = base + k;
        if (i < n && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) t_hit[i] = rh.ray.tfar[k];
      }
    }
  });
}

bool RayCaster::segmentHits(const Vec3& a_W, const Vec3& b_W) const {
  const Vec3 d = b_W - a_W;
  const double len = d.norm();
  if (len <= 0) return false;
  const Vec3 u = d / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  ray.org_x = static_cast<float>(a_W.x());
  ray.org_y = static_cast<float>(a_W.y());
  ray.org_z = static_cast<float>(a_W.z());
  ray.dir_x = static_cast<float>(u.x());
  ray.dir_y = static_cast<float>(u.y());
  ray.dir_z = static_cast<float>(u.z());
  ray.tnear = 0.0f;
  ray.tfar = static_cast<float>(len);
  ray.time = 0;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &ray);
  // rtcOccluded1 marks an occluded ray by setting tfar to -inf.
  return ray.tfar < 0.0f;
}

}  // namespace nbv::scene
