#pragma once
// Private to frame preparation: the incidence angle of a pixel from the depth image's local
// normal and the acos polynomial, each written once over a lane type L
// (core/simd_lanes.hpp) and instantiated for scalar, SSE2 and AVX2. Included by
// frame_prep.cpp, frame_prep_kernels.cpp and frame_prep_avx2.cpp; templates only, so that
// every instantiation has the internal linkage of its lane type.
//
// The normal (incidenceAngle in frame_prep.hpp): least-squares tangents along each image
// axis over offsets j in [-r, r], t = sum_j j (P_j - P_0) over the usable neighbours
// (inside the image, depth > 0, |z_j - z_0| <= jump_rel z_0), n = t_x x t_y, and
// cos theta = |n . P_0| / (|n| |P_0|), clamped to 1. Unusable neighbours add exactly 0
// (weight 0 times a finite difference), so a lane never branches.
#include <cstddef>

#include "frame_prep_lanes.hpp"
#include "probgrasp/core/simd_lanes.hpp"

namespace probgrasp::fusion::detail {
namespace {

/// The W pixels of a row starting at pixel index i: depth and back-projected x, y from
/// images (interior rows: every window pixel is inside the image).
template <class L>
struct RowWindow {
  const float *z, *x, *y;
  ptrdiff_t stride[2];  ///< pixel index step along u and v
  typename L::F zAt(int axis, int j) const { return L::load(z + j * stride[axis]); }
  typename L::F xAt(int axis, int j) const { return L::load(x + j * stride[axis]); }
  typename L::F yAt(int axis, int j) const { return L::load(y + j * stride[axis]); }
};

/// cos theta of the window's W centre pixels (depth z0 > 0); -1 where no normal exists.
/// kR > 0: the radius as a compile-time constant (the loops unrolled); 0: r at run time.
/// The window's size: +-radius px, neighbours with |z' - z| > jump_rel z ignored.
struct WindowSize {
  int radius;
  float jump_rel;
};

template <class L, int kR, class Win>
inline typename L::F cosTheta(const Win& win, const WindowSize& size) {
  using F = typename L::F;
  const int r = kR > 0 ? kR : size.radius;
  const float jump_rel = size.jump_rel;
  const F zero = L::set1(0.f), one = L::set1(1.f);
  const F z0 = win.zAt(0, 0), x0 = win.xAt(0, 0), y0 = win.yAt(0, 0);
  const F jump = L::mul(L::set1(jump_rel), z0);
  F t[2][3], used[2];
  for (int axis = 0; axis < 2; ++axis) {
    F t0 = zero, t1 = zero, t2 = zero, n = zero;
    for (int j = -r; j <= r; ++j) {
      if (j == 0) continue;
      const F zz = win.zAt(axis, j);
      const F ok = L::and_(L::cmpgt(zz, zero), L::cmple(L::abs(L::sub(zz, z0)), jump));
      n = L::add(n, L::and_(ok, one));
      const F w = L::and_(ok, L::set1(static_cast<float>(j)));
      t0 = L::add(t0, L::mul(w, L::sub(win.xAt(axis, j), x0)));
      t1 = L::add(t1, L::mul(w, L::sub(win.yAt(axis, j), y0)));
      t2 = L::add(t2, L::mul(w, L::sub(zz, z0)));
    }
    t[axis][0] = t0, t[axis][1] = t1, t[axis][2] = t2, used[axis] = n;
  }
  // n = t_x x t_y; the sums left to right
  const F n0 = L::sub(L::mul(t[0][1], t[1][2]), L::mul(t[0][2], t[1][1]));
  const F n1 = L::sub(L::mul(t[0][2], t[1][0]), L::mul(t[0][0], t[1][2]));
  const F n2 = L::sub(L::mul(t[0][0], t[1][1]), L::mul(t[0][1], t[1][0]));
  const F nn = L::sqrt(L::add(L::add(L::mul(n0, n0), L::mul(n1, n1)), L::mul(n2, n2)));
  const F dot = L::add(L::add(L::mul(n0, x0), L::mul(n1, y0)), L::mul(n2, z0));
  const F pn = L::sqrt(L::add(L::add(L::mul(x0, x0), L::mul(y0, y0)), L::mul(z0, z0)));
  const F c = L::min(L::div(L::abs(dot), L::mul(nn, pn)), one);  // NaN -> 1
  const F ok = L::and_(L::cmpgt(nn, zero), L::and_(L::cmpgt(used[0], zero), L::cmpgt(used[1], zero)));
  return simd::select<L>(ok, c, L::set1(-1.f));
}

/// cos theta of the pixels u in [r, w - r) of an interior row: L::W pixels at a time, the
/// rest one at a time (the same formula, so the same floats).
template <class L, int kR>
inline void cosRowR(const CosRowInput& row, float* cos) {
  const int w = row.width, r = row.radius;
  const ptrdiff_t stride[2] = {1, w};
  int u = r;
  for (; u + L::W <= w - r; u += L::W) {
    const RowWindow<L> win{row.z + u, row.x + u, row.y + u, {stride[0], stride[1]}};
    L::store(cos + u, cosTheta<L, kR>(win, {r, row.jump_rel}));
  }
  for (; u < w - r; ++u) {
    const RowWindow<simd::Scalar> win{row.z + u, row.x + u, row.y + u, {stride[0], stride[1]}};
    cos[u] = cosTheta<simd::Scalar, kR>(win, {r, row.jump_rel});
  }
}

template <class L>
inline void cosRow(const CosRowInput& row, float* cos) {
  switch (row.radius) {  // the window loop unrolled for the usual radii (the default is 3 px)
    case 2:
      return cosRowR<L, 2>(row, cos);
    case 3:
      return cosRowR<L, 3>(row, cos);
    case 4:
      return cosRowR<L, 4>(row, cos);
    default:
      return cosRowR<L, 0>(row, cos);
  }
}

/// acos on [0, 1] (Abramowitz & Stegun 4.4.46): |error| <= 2e-8 rad, far below what the
/// float cosine it is given carries (at c = 1 - 6e-8 a 1-ulp error in c moves theta by
/// 3e-4 rad), and several times cheaper than libm's acos. Horner form, in double.
template <class L>
inline typename L::D acosUnitLanes(typename L::D c) {
  auto k = [](double x) { return L::set1D(x); };
  typename L::D p = L::addD(L::mulD(k(-0.0012624911), c), k(0.0066700901));
  p = L::subD(L::mulD(p, c), k(0.0170881256));
  p = L::addD(L::mulD(p, c), k(0.0308918810));
  p = L::subD(L::mulD(p, c), k(0.0501743046));
  p = L::addD(L::mulD(p, c), k(0.0889789874));
  p = L::subD(L::mulD(p, c), k(0.2145988016));
  p = L::addD(L::mulD(p, c), k(1.5707963050));
  return L::mulD(L::sqrtD(L::subD(k(1.0), c)), p);
}

template <class L>
inline void acosUnitBatch(const double* c, size_t n, double* out) {
  size_t i = 0;
  for (; i + L::WD <= n; i += L::WD) L::storeD(out + i, acosUnitLanes<L>(L::loadD(c + i)));
  for (; i < n; ++i) out[i] = acosUnitLanes<simd::Scalar>(c[i]);
}

}  // namespace
}  // namespace probgrasp::fusion::detail
