#pragma once
// The block box of the truncation band around each pixel of one depth-image row, for the
// touched-block search of the sparse volume (tsdf_integrator.cpp).
//
// Pixel (u, v) at depth z lies at g = z (A u + B_v) + C in block units; its band touches the
// blocks floor(g - xr) .. floor(g + xr) per axis (xr = xi / block length), clamped to the
// grid. bandBoxesLanes computes these boxes for a whole row, written once over a lane type
// of doubles (core/simd_lanes.hpp) and instantiated for scalar, SSE2 and AVX2
// (band_blocks.cpp, band_blocks_avx2.cpp): the same double operations in the same order on
// every path and exact floors, so the boxes are identical (test_update_kernel_perf.cpp).
#include <cstdint>

#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/simd_lanes.hpp"

namespace probgrasp::fusion::detail {

struct BandRow {
  double A[3], B[3], C[3];  ///< g = z (A u + B) + C [blocks]
  double xr;                ///< truncation in blocks
  int hi_max[3];            ///< block dims - 1
};

/// Per pixel of a row: clamped box lo[a][u] .. hi[a][u] (empty, lo > hi, when the band
/// misses the grid on some axis). Meaningful only where the depth is > 0.
struct BandBoxOut {
  int32_t* lo[3];
  int32_t* hi[3];
};

/// Boxes of pixels [0, w) of a row.
using BandRowKernel = void (*)(const BandRow& r, const float* z, int w, const BandBoxOut& out);
/// The pixels u of a row whose blocks must be listed, in order, into `list` (returns how
/// many): u has a depth (z > 0), sigma^2 > 0 where `sigma_sq` is given, and a box inside
/// the grid, and the pixel before it does not have the same box while also meeting these
/// (its blocks were listed already: skipping u drops repeats only).
using BandListKernel = int (*)(const BandBoxOut& boxes, const float* z, const float* sigma_sq, int w, int32_t* list);

struct BandKernels {
  BandRowKernel boxes;
  BandListKernel changes;
};

namespace {

template <class L>
inline void bandBoxesLanes(const BandRow& r, const float* z, int w, const BandBoxOut& out) {
  auto boxes = [&](auto lane, int u) {
    using M = decltype(lane);
    const typename M::D uu = M::iotaD(u), zz = M::loadDFromFloat(z + u), xr = M::set1D(r.xr);
    for (int a = 0; a < 3; ++a) {
      const typename M::D g =
          M::addD(M::mulD(zz, M::addD(M::mulD(M::set1D(r.A[a]), uu), M::set1D(r.B[a]))), M::set1D(r.C[a]));
      M::storeInt32(out.lo[a] + u, M::maxD(M::floorD(M::subD(g, xr)), M::set1D(0.0)));
      M::storeInt32(out.hi[a] + u, M::minD(M::floorD(M::addD(g, xr)), M::set1D(double(r.hi_max[a]))));
    }
  };
  int u = 0;
  for (; u + L::WD <= w; u += L::WD) boxes(L{}, u);
  for (; u < w; ++u) boxes(simd::Scalar{}, u);
}

template <class L>
inline int bandChangesLanes(const BandBoxOut& b, const float* z, const float* sigma_sq, int w, int32_t* list) {
  int n = 0;
  // pixels u .. u + M::W - 1 (u >= 1: the pixel before is read)
  auto chunk = [&](auto lane, int u) {
    using M = decltype(lane);
    auto valid = [&](int q) {
      typename M::F ok = M::cmpgt(M::load(z + q), M::set1(0.f));
      if (sigma_sq) ok = M::and_(ok, M::cmpgt(M::load(sigma_sq + q), M::set1(0.f)));
      for (int a = 0; a < 3; ++a) ok = M::and_(ok, M::cmpleI(b.lo[a] + q, b.hi[a] + q));
      return ok;
    };
    typename M::F same = M::and_(M::cmpeqI(b.lo[0] + u, b.lo[0] + u - 1), M::cmpeqI(b.hi[0] + u, b.hi[0] + u - 1));
    for (int a = 1; a < 3; ++a)
      same = M::and_(same, M::and_(M::cmpeqI(b.lo[a] + u, b.lo[a] + u - 1), M::cmpeqI(b.hi[a] + u, b.hi[a] + u - 1)));
    int bits = M::maskBits(M::andnot(M::and_(valid(u - 1), same), valid(u)));
    while (bits) {
      list[n++] = u + __builtin_ctz(static_cast<unsigned>(bits));
      bits &= bits - 1;
    }
  };
  if (w <= 0) return 0;
  if (z[0] > 0 && (!sigma_sq || sigma_sq[0] > 0) && b.lo[0][0] <= b.hi[0][0] && b.lo[1][0] <= b.hi[1][0] &&
      b.lo[2][0] <= b.hi[2][0])
    list[n++] = 0;
  int u = 1;
  for (; u + L::W <= w; u += L::W) chunk(L{}, u);
  for (; u < w; ++u) chunk(simd::Scalar{}, u);
  return n;
}

}  // namespace

/// The kernels of `level` (at most the CPU's: simdLevel() or lower).
BandKernels bandKernels(SimdLevel level);
#if PROBGRASP_SIMD_AVX2_TU
BandKernels bandKernelsAvx2();
#endif

}  // namespace probgrasp::fusion::detail
