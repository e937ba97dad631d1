// Shading of a batch of hits: misses are written at once; the hits are compacted into
// lanes, their planes gathered, and the double-precision arithmetic (depth, normal,
// incidence) runs on all hit lanes at once without branches -- AVX2 when the CPU has it,
// else SSE2, as core/cpu_dispatch's simdLevel() says -- so the divisions and square roots
// of different pixels overlap and data-dependent branches cannot mispredict. The
// arithmetic: renderer_shade_kernel.hpp.
#include "renderer_shade.hpp"

#include <cmath>
#include <cstring>

#include "renderer_shade_kernel.hpp"

namespace probgrasp::geometry::detail {
namespace {

LaneFrame laneFrame(const FrameRays& f) {
  LaneFrame lf;
  std::memcpy(lf.R, f.R, sizeof lf.R);
  std::memcpy(lf.o, f.o, sizeof lf.o);
  lf.max_depth = f.max_depth;
  return lf;
}

}  // namespace

void shadeLanesScalar(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out) {
  shadeLanesKernel<simd::Scalar>(f, in, count, out);
}

void shadeLanesSse2(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out) {
#if defined(__SSE2__)
  shadeLanesKernel<simd::Sse2>(f, in, count, out);
#else
  shadeLanesKernel<simd::Scalar>(f, in, count, out);
#endif
}

ShadeLanes shadeLanesFor(SimdLevel level) {
#if PROBGRASP_SIMD_AVX2_TU
  if (level == SimdLevel::Avx2) return shadeLanesAvx2;
#endif
  return level == SimdLevel::Scalar ? shadeLanesScalar : shadeLanesSse2;
}

void shadeBatch(const SceneData& s, const FrameRays& f, const HitBatch& h, const OutputPixels& out) {
  const ShadeLanes shadeLanes = shadeLanesFor(simdLevel());
  // Locals (and __restrict): an int32 store could otherwise alias out.width or h.u and
  // force reloads after every store.
  const size_t width = static_cast<size_t>(out.width);
  float* __restrict depth = out.depth;
  float* __restrict normal = out.normal;
  std::int32_t* __restrict object_id = out.object_id;
  std::int32_t* __restrict material = out.material;
  float* __restrict incidence = out.incidence;
  const Plane* const* planes = s.planes.data();
  LaneInputs in;
  size_t lane_px[kLanes];
  std::int32_t lane_id[kLanes], lane_material[kLanes];
  int n = 0;
  const int count = h.count;
  for (int i = 0; i < count; ++i) {
    const int u = h.u[i], v = h.v[i];
    const size_t px = static_cast<size_t>(v) * width + u;
    const std::uint32_t g = h.geom_id[i];
    if (g == RTC_INVALID_GEOMETRY_ID) {
      depth[px] = 0.0f;
      normal[3 * px] = normal[3 * px + 1] = normal[3 * px + 2] = 0.0f;
      object_id[px] = 0;
      material[px] = -1;
      incidence[px] = 0.0f;
      continue;
    }
    const Plane& p = planes[g][h.prim_id[i]];
    in.n0[n] = p.n[0];
    in.n1[n] = p.n[1];
    in.n2[n] = p.n[2];
    in.pd[n] = p.d;
    in.t[n] = h.t[i];
    in.dx[n] = h.dir_W[0][i];
    in.dy[n] = h.dir_W[1][i];
    in.dz[n] = h.dir_W[2][i];
    in.x_C[n] = f.x_C[u];
    in.y_C[n] = f.y_C[v];
    in.x_sq[n] = f.x_sq[u];
    in.y_sq[n] = f.y_sq[v];
    lane_px[n] = px;
    lane_id[n] = s.object_id[g];
    lane_material[n] = s.material[g];
    ++n;
  }
  if (n == 0) return;
  const int padded = (n + 3) & ~3;
  for (int k = n; k < padded; ++k) {
    in.n0[k] = in.n1[k] = in.n2[k] = in.pd[k] = 0.0;
    in.t[k] = 1.0;
    in.dx[k] = in.dy[k] = in.dz[k] = in.x_C[k] = in.y_C[k] = in.x_sq[k] = in.y_sq[k] = 0.0;
  }
  LaneOutputs r;
  shadeLanes(laneFrame(f), in, padded, r);
  for (int k = 0; k < n; ++k) {
    const size_t px = lane_px[k];
    std::uint64_t keep;
    std::memcpy(&keep, &r.keep[k], sizeof keep);
    depth[px] = r.depth[k];
    normal[3 * px] = r.n0[k];
    normal[3 * px + 1] = r.n1[k];
    normal[3 * px + 2] = r.n2[k];
    object_id[px] = keep ? lane_id[k] : 0;
    material[px] = keep ? lane_material[k] : -1;
    incidence[px] = r.incidence[k];
  }
}

}  // namespace probgrasp::geometry::detail
