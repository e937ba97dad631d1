// Primary rays to Embree, one at a time (rtcIntersect1) or as coherent packets of 4/8/16
// over 2x2 / 4x2 / 4x4 pixel tiles, then shaded in batches of up to 16 (renderer_shade).
#include "renderer_trace.hpp"

#include "renderer_shade.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace probgrasp::geometry::detail {
namespace {

/// After tracing: fetch the batch's hit planes (scattered over MBs) before shading, so
/// the cache misses overlap instead of queueing.
void prefetchPlanes(const SceneData& s, const HitBatch& h) {
  for (int i = 0; i < h.count; ++i) {
    if (h.geom_id[i] != RTC_INVALID_GEOMETRY_ID) {
      __builtin_prefetch(&s.planes[h.geom_id[i]][h.prim_id[i]]);
    }
  }
}

void traceRowsSingle(const SceneData& s, const FrameRays& f, int v0, int v1, const OutputPixels& out) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  HitBatch h;
  for (int v = v0; v < v1; ++v) {
    for (int u0 = 0; u0 < f.width; u0 += HitBatch::kMax) {
      h.count = 0;
      for (int u = u0; u < f.width && u < u0 + HitBatch::kMax; ++u) {
        const int i = h.count++;
        double d[3];
        f.directionW(u, v, d);
        RTCRayHit rh;
        rh.ray.org_x = f.org[0];
        rh.ray.org_y = f.org[1];
        rh.ray.org_z = f.org[2];
        rh.ray.dir_x = static_cast<float>(d[0]);
        rh.ray.dir_y = static_cast<float>(d[1]);
        rh.ray.dir_z = static_cast<float>(d[2]);
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = f.tfar;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(s.scene, &ctx, &rh);
        h.u[i] = u;
        h.v[i] = v;
        h.geom_id[i] = rh.hit.geomID;
        h.prim_id[i] = rh.hit.primID;
        h.t[i] = rh.ray.tfar;
        for (int c = 0; c < 3; ++c) h.dir_W[c][i] = d[c];
      }
      prefetchPlanes(s, h);
      shadeBatch(s, f, h, out);
    }
  }
}

/// Directions of the kW pixels (tu .. tu + kW - 1, v) into lanes i0 .. i0 + kW - 1: double
/// into the batch, float into Embree's packet (past the border too: kPad).
template <int kW>
inline void tileRowDirections(const FrameRays& f, int tu, int v, int i0, HitBatch& h, float* dir_x, float* dir_y,
                              float* dir_z) {
#if defined(__SSE2__)
  if constexpr (kW == 4) {
    const __m128d rx = _mm_set1_pd(f.row_x[v]), ry = _mm_set1_pd(f.row_y[v]), rz = _mm_set1_pd(f.row_z[v]);
    const __m128d r02 = _mm_set1_pd(f.R[0][2]), r12 = _mm_set1_pd(f.R[1][2]);
    __m128 fx[2], fy[2], fz[2];
    for (int half = 0; half < 2; ++half) {
      const int u = tu + 2 * half, i = i0 + 2 * half;
      const __m128d dx = _mm_add_pd(_mm_add_pd(_mm_loadu_pd(&f.col_x[u]), rx), r02);
      const __m128d dy = _mm_add_pd(_mm_add_pd(_mm_loadu_pd(&f.col_y[u]), ry), r12);
      const __m128d dz = _mm_add_pd(_mm_loadu_pd(&f.col_z[u]), rz);
      _mm_store_pd(&h.dir_W[0][i], dx);
      _mm_store_pd(&h.dir_W[1][i], dy);
      _mm_store_pd(&h.dir_W[2][i], dz);
      fx[half] = _mm_cvtpd_ps(dx);
      fy[half] = _mm_cvtpd_ps(dy);
      fz[half] = _mm_cvtpd_ps(dz);
    }
    _mm_store_ps(dir_x + i0, _mm_movelh_ps(fx[0], fx[1]));
    _mm_store_ps(dir_y + i0, _mm_movelh_ps(fy[0], fy[1]));
    _mm_store_ps(dir_z + i0, _mm_movelh_ps(fz[0], fz[1]));
    return;
  }
#endif
  for (int c = 0; c < kW; ++c) {
    double d[3];
    f.directionW(tu + c, v, d);
    for (int k = 0; k < 3; ++k) h.dir_W[k][i0 + c] = d[k];
    dir_x[i0 + c] = static_cast<float>(d[0]);
    dir_y[i0 + c] = static_cast<float>(d[1]);
    dir_z[i0 + c] = static_cast<float>(d[2]);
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

template <int N>
void traceRowsPacket(const SceneData& s, const FrameRays& f, int v0, int v1, const OutputPixels& out) {
  using T = PacketTraits<N>;
  static_assert(N <= HitBatch::kMax, "one packet must fit a batch");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) typename T::RayHit rh;
  alignas(64) int valid[N];
  // The fields that do not depend on the pixel, once (Embree writes only tfar and hit).
  for (int i = 0; i < N; ++i) {
    rh.ray.org_x[i] = f.org[0];
    rh.ray.org_y[i] = f.org[1];
    rh.ray.org_z[i] = f.org[2];
    rh.ray.tnear[i] = 0.0f;
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
  }
  // Two batches: a tile is traced (and its hit planes prefetched) before the previous
  // tile is shaded, so the planes' cache misses are hidden behind Embree's work.
  HitBatch batches[2];
  int current = 0;
  bool pending = false;

  const int width = f.width;  // a local: the int stores below could alias f.width
  for (int tv = v0; tv < v1; tv += T::kH) {
    for (int tu = 0; tu < width; tu += T::kW) {
      HitBatch& h = batches[current];
      const bool all_valid = tu + T::kW <= width && tv + T::kH <= v1;
      for (int i = 0; i < N; ++i) {
        const int u = tu + i % T::kW, v = tv + i / T::kW;
        h.u[i] = u;
        h.v[i] = v;
        valid[i] = (u < width && v < v1) ? -1 : 0;
      }
      for (int i = 0; i < N; ++i) rh.ray.tfar[i] = f.tfar;
      for (int i = 0; i < N; ++i) rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      for (int i = 0; i < N; ++i) rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      for (int j = 0; j < T::kH; ++j) {
        tileRowDirections<T::kW>(f, tu, tv + j, j * T::kW, h, rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
      }
      T::intersect(valid, s.scene, &ctx, &rh);
      if (all_valid) {
        h.count = N;
        for (int i = 0; i < N; ++i) {
          h.geom_id[i] = rh.hit.geomID[i];
          h.prim_id[i] = rh.hit.primID[i];
          h.t[i] = rh.ray.tfar[i];
        }
      } else {  // at the image border: keep the lanes inside
        h.count = 0;
        for (int i = 0; i < N; ++i) {
          if (!valid[i]) continue;
          const int k = h.count++;
          h.u[k] = h.u[i];
          h.v[k] = h.v[i];
          for (int c = 0; c < 3; ++c) h.dir_W[c][k] = h.dir_W[c][i];
          h.geom_id[k] = rh.hit.geomID[i];
          h.prim_id[k] = rh.hit.primID[i];
          h.t[k] = rh.ray.tfar[i];
        }
      }
      prefetchPlanes(s, h);
      if (pending) shadeBatch(s, f, batches[1 - current], out);
      pending = true;
      current = 1 - current;
    }
  }
  if (pending) shadeBatch(s, f, batches[1 - current], out);
}

}  // namespace

void traceRows(const SceneData& s, const FrameRays& f, Renderer::RayMode mode, int v0, int v1, RenderedView& view) {
  const OutputPixels out(view);
  switch (mode) {
    case Renderer::RayMode::kSingle:
      return traceRowsSingle(s, f, v0, v1, out);
    case Renderer::RayMode::kPacket4:
      return traceRowsPacket<4>(s, f, v0, v1, out);
    case Renderer::RayMode::kPacket8:
      return traceRowsPacket<8>(s, f, v0, v1, out);
    case Renderer::RayMode::kPacket16:
      return traceRowsPacket<16>(s, f, v0, v1, out);
  }
}

}  // namespace probgrasp::geometry::detail
