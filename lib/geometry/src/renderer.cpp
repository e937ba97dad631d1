// Embree 3 depth renderer. Embree finds the hit triangle in single precision; the depth is
// then recomputed in double precision as the intersection of the pixel ray with that
// triangle's plane, so depth errors are ~1e-12 m instead of float epsilon x distance.
//
// Camera rays use the unnormalised direction d_C = ((u - cx) / fx, (v - cy) / fy, 1)
// (eq 1 with z = 1), so the ray parameter t of a hit *is* its z depth.
#include "probgrasp/geometry/renderer.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::geometry {
namespace {

void embreeError(void* /*user*/, RTCError code, const char* message) {
  spdlog::error("embree: error {}: {}", static_cast<int>(code), message ? message : "");
}

/// One Embree device for the process (creating one is expensive; they are thread-safe).
RTCDevice sharedDevice() {
  static RTCDevice device = nullptr;
  static std::once_flag once;
  std::call_once(once, [] {
    device = rtcNewDevice(nullptr);
    if (!device) {
      throw DataError("embree: rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
    }
    rtcSetDeviceErrorFunction(device, embreeError, nullptr);
  });
  return device;
}

/// Per-triangle plane in world coordinates (double): unit normal n and offset n . x = d.
struct Plane {
  Eigen::Vector3d n;
  double d;
};

struct Geometry {
  int object_id = 0;
  int material = 0;
  std::vector<Plane> planes;
};

struct SceneData {
  RTCScene scene = nullptr;
  std::vector<Geometry> geometries;  // indexed by Embree geomID
};

}  // namespace

struct Renderer::Impl : SceneData {
  std::vector<RenderMesh> pending;
  size_t triangles = 0;
  bool built = false;
  RayMode mode = RayMode::kPacket16;

  ~Impl() {
    if (scene) {
      rtcReleaseScene(scene);
    }
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

void Renderer::add(const RenderMesh& mesh) {
  if (!mesh.mesh) {
    throw UsageError("Renderer::add: null mesh");
  }
  if (impl_->built) {
    throw UsageError("Renderer::add: called after build()");
  }
  mesh.mesh->validate("render mesh (object id " + std::to_string(mesh.object_id) + ")");
  impl_->pending.push_back(mesh);
}

void Renderer::setRayMode(RayMode mode) { impl_->mode = mode; }
Renderer::RayMode Renderer::rayMode() const { return impl_->mode; }

void Renderer::build() {
  Impl& s = *impl_;
  if (s.built) {
    throw UsageError("Renderer::build: called twice");
  }
  RTCDevice device = sharedDevice();
  s.scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_MEDIUM);
  for (const RenderMesh& rm : s.pending) {
    const TriangleMesh& m = *rm.mesh;
    if (m.triangles.empty()) {
      continue;
    }
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.vertices.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      throw DataError("embree: cannot allocate geometry buffers");
    }
    std::vector<Eigen::Vector3d> world(m.vertices.size());
    for (size_t i = 0; i < m.vertices.size(); ++i) {
      world[i] = rm.T_W_O * m.vertices[i].cast<double>();
      for (int c = 0; c < 3; ++c) {
        vb[3 * i + c] = static_cast<float>(world[i][c]);
      }
    }
    Geometry g;
    g.object_id = rm.object_id;
    g.material = rm.material;
    g.planes.resize(m.triangles.size());
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      const auto& t = m.triangles[i];
      for (int c = 0; c < 3; ++c) {
        ib[3 * i + c] = static_cast<unsigned>(t[c]);
      }
      const Eigen::Vector3d n = (world[t[1]] - world[t[0]]).cross(world[t[2]] - world[t[0]]);
      const double len = n.norm();
      g.planes[i].n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
      g.planes[i].d = g.planes[i].n.dot(world[t[0]]);
    }
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(s.scene, geom);
    rtcReleaseGeometry(geom);
    if (id != s.geometries.size()) {
      throw DataError("embree: unexpected geometry id");
    }
    s.triangles += m.triangles.size();
    s.geometries.push_back(std::move(g));
  }
  rtcCommitScene(s.scene);
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) {
    throw DataError("embree: building the scene of " + std::to_string(s.triangles) + " triangles failed (error " +
                    std::to_string(static_cast<int>(error)) + ", see log)");
  }
  s.pending.clear();
  s.built = true;
}

size_t Renderer::triangleCount() const {
  if (impl_->built) {
    return impl_->triangles;
  }
  size_t n = 0;
  for (const auto& m : impl_->pending) {
    n += m.mesh->triangleCount();
  }
  return n;
}

namespace {

struct Frame {
  const Intrinsics* k;
  Eigen::Matrix3d R;  // R_W_C
  Eigen::Vector3d o;  // camera centre in world
  float org[3];
  double max_depth;
  double inv_fx, inv_fy;
};

Eigen::Vector3d cameraRay(int u, int v, const Frame& f) {
  return {(u - f.k->cx) * f.inv_fx, (v - f.k->cy) * f.inv_fy, 1.0};
}

/// acos on [0, 1], Abramowitz & Stegun 4.4.46 (|error| <= 2.2e-8 rad over [0, 1]).
inline double acosUnit(double c) {
  const double p = ((((((-0.0012624911 * c + 0.0066700901) * c - 0.0170881256) * c + 0.0308918810) * c -
                       0.0501743046) * c + 0.0889789874) * c - 0.2145988016) * c + 1.5707963050;
  return std::sqrt(1.0 - c) * p;
}

void writeMiss(int u, int v, RenderedView& out) {
  out.depth(u, v) = 0.0f;
  out.normal_C(u, v) = Eigen::Vector3f::Zero();
  out.object_id(u, v) = 0;
  out.material(u, v) = -1;
  out.incidence_rad(u, v) = 0.0f;
}

/// Fills pixel (u, v) (every channel, so buffers can be reused) from an Embree hit (geomID, primID, float t).
void shade(const SceneData& s, const Frame& f, int u, int v, unsigned geom_id, unsigned prim_id, float t_float,
           RenderedView& out) {
  if (geom_id == RTC_INVALID_GEOMETRY_ID) {
    return writeMiss(u, v, out);
  }
  const Geometry& g = s.geometries[geom_id];
  const Plane& plane = g.planes[prim_id];
  const Eigen::Vector3d d_C = cameraRay(u, v, f);
  const Eigen::Vector3d d_W = f.R * d_C;
  const double denom = plane.n.dot(d_W);
  double z = t_float;
  // Double-precision ray/plane intersection; the float t is kept for (near-)grazing rays.
  if (std::abs(denom) > 1e-12) {
    z = (plane.d - plane.n.dot(f.o)) / denom;
  }
  if (!(z > 0) || z > f.max_depth) {
    return writeMiss(u, v, out);
  }
  Eigen::Vector3d n_C = f.R.transpose() * plane.n;
  if (n_C.dot(d_C) > 0) {
    n_C = -n_C;  // face the camera
  }
  // Angle between the ray and the normal from cos theta = |n . d| / |d| in double (|n . d|
  // is |denom|: rotations keep dot products) with a polynomial acos (|error| <= 2.2e-8 rad;
  // double keeps acos's ill-conditioning at theta -> 0 below 1e-8 rad), instead of the
  // cross product and atan2f that were ~11 % of a frame.
  const double cos_theta = std::min(1.0, std::abs(denom) / d_C.norm());
  out.depth(u, v) = static_cast<float>(z);
  out.normal_C(u, v) = n_C.cast<float>();
  out.object_id(u, v) = g.object_id;
  out.material(u, v) = g.material;
  out.incidence_rad(u, v) = static_cast<float>(acosUnit(cos_theta));
}

void setRay1(const Frame& f, int u, int v, RTCRayHit& rh) {
  const Eigen::Vector3d d = f.R * cameraRay(u, v, f);
  rh.ray.org_x = f.org[0];
  rh.ray.org_y = f.org[1];
  rh.ray.org_z = f.org[2];
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::nextafter(static_cast<float>(f.max_depth), std::numeric_limits<float>::infinity());
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

void renderRowsSingle(const SceneData& s, const Frame& f, int v0, int v1, RenderedView& out) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int v = v0; v < v1; ++v) {
    for (int u = 0; u < f.k->width; ++u) {
      RTCRayHit rh;
      setRay1(f, u, v, rh);
      rtcIntersect1(s.scene, &ctx, &rh);
      shade(s, f, u, v, rh.hit.geomID, rh.hit.primID, rh.ray.tfar, out);
    }
  }
}

template <int N>
struct PacketTraits;
template <>
struct PacketTraits<4> {
  using RayHit = RTCRayHit4;
  static constexpr int kW = 2, kH = 2;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RayHit* rh) {
    rtcIntersect4(valid, scene, ctx, rh);
  }
};
template <>
struct PacketTraits<8> {
  using RayHit = RTCRayHit8;
  static constexpr int kW = 4, kH = 2;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RayHit* rh) {
    rtcIntersect8(valid, scene, ctx, rh);
  }
};
template <>
struct PacketTraits<16> {
  using RayHit = RTCRayHit16;
  static constexpr int kW = 4, kH = 4;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RayHit* rh) {
    rtcIntersect16(valid, scene, ctx, rh);
  }
};

/// Packets of N rays over kW x kH pixel tiles; rows [v0, v1) with (v1 - v0) % kH == 0
/// except at the image bottom, where missing rows are masked out.
template <int N>
void renderRowsPacket(const SceneData& s, const Frame& f, int v0, int v1, RenderedView& out) {
  using T = PacketTraits<N>;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const float tfar = std::nextafter(static_cast<float>(f.max_depth), std::numeric_limits<float>::infinity());
  alignas(64) typename T::RayHit rh;
  alignas(64) int valid[N];
  int pu[N], pv[N];
  for (int tv = v0; tv < v1; tv += T::kH) {
    for (int tu = 0; tu < f.k->width; tu += T::kW) {
      for (int i = 0; i < N; ++i) {
        const int u = tu + i % T::kW, v = tv + i / T::kW;
        pu[i] = u;
        pv[i] = v;
        valid[i] = (u < f.k->width && v < v1) ? -1 : 0;
        const Eigen::Vector3d d = f.R * cameraRay(u, v, f);
        rh.ray.org_x[i] = f.org[0];
        rh.ray.org_y[i] = f.org[1];
        rh.ray.org_z[i] = f.org[2];
        rh.ray.dir_x[i] = static_cast<float>(d.x());
        rh.ray.dir_y[i] = static_cast<float>(d.y());
        rh.ray.dir_z[i] = static_cast<float>(d.z());
        rh.ray.tnear[i] = 0.0f;
        rh.ray.tfar[i] = tfar;
        rh.ray.time[i] = 0.0f;
        rh.ray.mask[i] = 0xFFFFFFFFu;
        rh.ray.id[i] = static_cast<unsigned>(i);
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      T::intersect(valid, s.scene, &ctx, &rh);
      // The hit triangles' planes are scattered over MBs (32 B per triangle): fetch all of
      // the packet's before shading, so the cache misses overlap instead of queueing.
      for (int i = 0; i < N; ++i) {
        if (valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) {
          __builtin_prefetch(&s.geometries[rh.hit.geomID[i]].planes[rh.hit.primID[i]]);
        }
      }
      for (int i = 0; i < N; ++i) {
        if (valid[i]) {
          shade(s, f, pu[i], pv[i], rh.hit.geomID[i], rh.hit.primID[i], rh.ray.tfar[i], out);
        }
      }
    }
  }
}

}  // namespace

RenderedView Renderer::render(const Intrinsics& k, const Transform& T_W_C, double max_depth_m) const {
  RenderedView out;
  renderInto(k, T_W_C, out, max_depth_m);
  return out;
}

namespace {
template <typename T>
void ensureSize(Image<T>& image, int width, int height, const T& fill) {
  if (image.width() != width || image.height() != height) {
    image = Image<T>(width, height, fill);
  }
}
}  // namespace

void Renderer::renderInto(const Intrinsics& k, const Transform& T_W_C, RenderedView& out, double max_depth_m) const {
  const Impl& s = *impl_;
  if (!s.built) {
    throw UsageError("Renderer::render: build() was not called");
  }
  k.validate("render intrinsics");
  if (!(max_depth_m > 0) || !std::isfinite(max_depth_m)) {
    throwUsageError("max_depth_m", "must be positive and finite");
  }
  // Every pixel is written below, so same-sized buffers are reused as they are.
  ensureSize(out.depth, k.width, k.height, 0.0f);
  ensureSize(out.normal_C, k.width, k.height, Eigen::Vector3f::Zero().eval());
  ensureSize(out.object_id, k.width, k.height, 0);
  ensureSize(out.incidence_rad, k.width, k.height, 0.0f);
  ensureSize(out.material, k.width, k.height, -1);

  Frame f;
  f.k = &k;
  f.R = T_W_C.linear();
  f.o = T_W_C.translation();
  for (int c = 0; c < 3; ++c) {
    f.org[c] = static_cast<float>(f.o[c]);
  }
  f.max_depth = max_depth_m;
  f.inv_fx = 1.0 / k.fx;
  f.inv_fy = 1.0 / k.fy;

  // Fixed chunks of rows (a multiple of every packet height): identical output for any
  // thread count, since every pixel is computed independently.
  constexpr int kRowsPerChunk = 8;
  const RayMode mode = s.mode;
  parallelForChunks(static_cast<size_t>(k.height), kRowsPerChunk, [&](size_t b, size_t e) {
    const int v0 = static_cast<int>(b), v1 = static_cast<int>(e);
    switch (mode) {
      case RayMode::kSingle:
        renderRowsSingle(s, f, v0, v1, out);
        break;
      case RayMode::kPacket4:
        renderRowsPacket<4>(s, f, v0, v1, out);
        break;
      case RayMode::kPacket8:
        renderRowsPacket<8>(s, f, v0, v1, out);
        break;
      case RayMode::kPacket16:
        renderRowsPacket<16>(s, f, v0, v1, out);
        break;
    }
  });
}

}  // namespace probgrasp::geometry
