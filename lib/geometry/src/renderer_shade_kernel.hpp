#pragma once
// Private to the renderer: the shading arithmetic of renderer_shade.cpp, written once over
// a lane type L (core/simd_lanes.hpp: L::WD doubles per value) and instantiated for scalar
// and SSE2 (renderer_shade.cpp) and AVX2 (renderer_shade_avx2.cpp). Templates only, so
// every instantiation has the internal linkage of its lane type.
//
// Every operation and its order is that of the per-pixel Eigen code it replaced (dot
// products and R^T n summed as ((a0 + a1) + a2), |d_C| = sqrt((x^2 + y^2) + 1), the acos
// polynomial in Horner form), and no path fuses a multiply-add, so the results are
// bit-identical to it on every path (tests/geometry/test_renderer_lanes.cpp;
// bench/geometry/render_digest compares whole renders).
#include "probgrasp/core/simd_lanes.hpp"
#include "renderer_lanes.hpp"

namespace probgrasp::geometry::detail {
namespace {

/// Abramowitz & Stegun 4.4.46: acos(c) = sqrt(1 - c) p(c) on [0, 1], |error| <= 2.2e-8 rad.
constexpr double kAcos[8] = {-0.0012624911, 0.0066700901, -0.0170881256, 0.0308918810,
                             -0.0501743046, 0.0889789874, -0.2145988016, 1.5707963050};

template <class L>
inline typename L::D dot3(typename L::D a0, typename L::D b0, typename L::D a1, typename L::D b1, typename L::D a2,
                          typename L::D b2) {
  return L::addD(L::addD(L::mulD(a0, b0), L::mulD(a1, b1)), L::mulD(a2, b2));
}

template <class L>
inline void shadeLanesKernel(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out) {
  using D = typename L::D;
  const D sign = L::set1D(-0.0), zero = L::set1D(0.0), one = L::set1D(1.0);
  const D eps = L::set1D(1e-12), max_depth = L::set1D(f.max_depth);
  const D o0 = L::set1D(f.o[0]), o1 = L::set1D(f.o[1]), o2 = L::set1D(f.o[2]);
  D r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = L::set1D(f.R[i][j]);
  for (int i = 0; i < count; i += L::WD) {
    const D n0 = L::loadD(in.n0 + i), n1 = L::loadD(in.n1 + i), n2 = L::loadD(in.n2 + i);
    const D denom = dot3<L>(n0, L::loadD(in.dx + i), n1, L::loadD(in.dy + i), n2, L::loadD(in.dz + i));
    const D n_dot_o = dot3<L>(n0, o0, n1, o1, n2, o2);
    const D abs_denom = L::andnotD(sign, denom);
    // Double-precision ray/plane intersection; the float t is kept for (near-)grazing rays.
    const D depth = simd::selectD<L>(L::cmpgtD(abs_denom, eps), L::divD(L::subD(L::loadD(in.pd + i), n_dot_o), denom),
                                     L::loadD(in.t + i));
    const D keep = L::andD(L::cmpgtD(depth, zero), L::cmpngtD(depth, max_depth));
    // Camera-frame normal R^T n, turned to face the camera (n_C . d_C > 0: flip the sign).
    D a[3];
    for (int j = 0; j < 3; ++j) a[j] = dot3<L>(r[0][j], n0, r[1][j], n1, r[2][j], n2);
    // (a0 x + a1 y) + a2 * 1: the * 1 is exact, so it is left out.
    const D facing = L::addD(L::addD(L::mulD(a[0], L::loadD(in.x_C + i)), L::mulD(a[1], L::loadD(in.y_C + i))), a[2]);
    const D flip = L::andD(L::cmpgtD(facing, zero), sign);
    // cos theta = |n . d| / |d| (|n . d| is |denom|: rotations keep dot products), clamped
    // to 1 (NaN -> 1, as std::min(1.0, ratio)); acos in double, where its ill-conditioning
    // at theta -> 0 stays below 1e-8 rad.
    const D norm = L::sqrtD(L::addD(L::addD(L::loadD(in.x_sq + i), L::loadD(in.y_sq + i)), one));
    const D ratio = L::divD(abs_denom, norm);
    const D c = simd::selectD<L>(L::cmpltD(ratio, one), ratio, one);
    D p = L::mulD(L::set1D(kAcos[0]), c);
    for (int k = 1; k < 7; ++k) p = L::mulD(L::addD(p, L::set1D(kAcos[k])), c);
    p = L::addD(p, L::set1D(kAcos[7]));
    const D incidence = L::mulD(L::sqrtD(L::subD(one, c)), p);
    // Not kept: all zero (and with the mask gives +0.0).
    L::storeDAsFloats(out.depth + i, L::andD(keep, depth));
    L::storeDAsFloats(out.n0 + i, L::andD(keep, L::xorD(a[0], flip)));
    L::storeDAsFloats(out.n1 + i, L::andD(keep, L::xorD(a[1], flip)));
    L::storeDAsFloats(out.n2 + i, L::andD(keep, L::xorD(a[2], flip)));
    L::storeDAsFloats(out.incidence + i, L::andD(keep, incidence));
    L::storeD(out.keep + i, keep);
  }
}

}  // namespace
}  // namespace probgrasp::geometry::detail
