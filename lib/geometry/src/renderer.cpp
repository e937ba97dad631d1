// Embree 3 depth renderer: scene building and the public entry points. Embree finds the
// hit triangle in single precision; the depth is then recomputed in double precision as the
// intersection of the pixel ray with that triangle's plane (renderer_shade.cpp), so depth
// errors are ~1e-12 m instead of float epsilon x distance. Rays: renderer_rays.hpp;
// tracing in the four ray modes: renderer_trace.cpp.
#include "probgrasp/geometry/renderer.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <mutex>
#include <string>

#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "renderer_rays.hpp"
#include "renderer_scene.hpp"
#include "renderer_trace.hpp"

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

}  // namespace

struct Renderer::Impl : detail::SceneData {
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
    std::vector<detail::Plane> planes(m.triangles.size());
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      const auto& t = m.triangles[i];
      for (int c = 0; c < 3; ++c) {
        ib[3 * i + c] = static_cast<unsigned>(t[c]);
      }
      const Eigen::Vector3d n = (world[t[1]] - world[t[0]]).cross(world[t[2]] - world[t[0]]);
      const double len = n.norm();
      const Eigen::Vector3d unit = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) planes[i].n[c] = unit[c];
      planes[i].d = unit.dot(world[t[0]]);
    }
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(s.scene, geom);
    rtcReleaseGeometry(geom);
    if (id != s.planes.size()) {
      throw DataError("embree: unexpected geometry id");
    }
    s.plane_store.push_back(std::move(planes));  // moving keeps the data pointer
    s.planes.push_back(s.plane_store.back().data());
    s.object_id.push_back(rm.object_id);
    s.material.push_back(rm.material);
    s.triangles += m.triangles.size();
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

  const detail::FrameRays f(k, T_W_C, max_depth_m);
  // Fixed chunks of rows (a multiple of every packet height): identical output for any
  // thread count, since every pixel is computed independently.
  constexpr int kRowsPerChunk = 8;
  const RayMode mode = s.mode;
  parallelForChunks(static_cast<size_t>(k.height), kRowsPerChunk, [&](size_t b, size_t e) {
    detail::traceRows(s, f, mode, static_cast<int>(b), static_cast<int>(e), out);
  });
}

}  // namespace probgrasp::geometry
