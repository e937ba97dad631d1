#pragma once
// Private to the renderer: the shading arithmetic of renderer_shade.cpp, written once over
// a SIMD type S (S::W lanes of double) and instantiated for SSE2 and AVX2. Include only
// from those two .cpp files, inside an anonymous namespace.
//
// Every operation and its order is that of the per-pixel Eigen code it replaced (dot
// products and R^T n summed as ((a0 + a1) + a2), |d_C| = sqrt((x^2 + y^2) + 1), the acos
// polynomial in Horner form), and neither SSE2 nor AVX2 without FMA fuses a multiply-add,
// so the results are bit-identical to it on every path; bench/geometry/render_digest checks.

/// Abramowitz & Stegun 4.4.46: acos(c) = sqrt(1 - c) p(c) on [0, 1], |error| <= 2.2e-8 rad.
constexpr double kAcos[8] = {-0.0012624911, 0.0066700901, -0.0170881256, 0.0308918810,
                             -0.0501743046, 0.0889789874, -0.2145988016, 1.5707963050};

template <class S>
inline typename S::D dot3(typename S::D a0, typename S::D b0, typename S::D a1, typename S::D b1, typename S::D a2,
                          typename S::D b2) {
  return S::add(S::add(S::mul(a0, b0), S::mul(a1, b1)), S::mul(a2, b2));
}

/// mask ? a : b, lane by lane (mask lanes all ones or all zeros).
template <class S>
inline typename S::D blend(typename S::D mask, typename S::D a, typename S::D b) {
  return S::or_(S::and_(mask, a), S::andnot(mask, b));
}

template <class S>
inline void shadeLanesKernel(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out) {
  using D = typename S::D;
  const D sign = S::set1(-0.0), zero = S::set1(0.0), one = S::set1(1.0);
  const D eps = S::set1(1e-12), max_depth = S::set1(f.max_depth);
  const D o0 = S::set1(f.o[0]), o1 = S::set1(f.o[1]), o2 = S::set1(f.o[2]);
  D r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = S::set1(f.R[i][j]);
  for (int i = 0; i < count; i += S::W) {
    const D n0 = S::load(in.n0 + i), n1 = S::load(in.n1 + i), n2 = S::load(in.n2 + i);
    const D denom = dot3<S>(n0, S::load(in.dx + i), n1, S::load(in.dy + i), n2, S::load(in.dz + i));
    const D n_dot_o = dot3<S>(n0, o0, n1, o1, n2, o2);
    const D abs_denom = S::andnot(sign, denom);
    // Double-precision ray/plane intersection; the float t is kept for (near-)grazing rays.
    const D depth =
        blend<S>(S::cmpgt(abs_denom, eps), S::div(S::sub(S::load(in.pd + i), n_dot_o), denom), S::load(in.t + i));
    const D keep = S::and_(S::cmpgt(depth, zero), S::cmpngt(depth, max_depth));
    // Camera-frame normal R^T n, turned to face the camera (n_C . d_C > 0: flip the sign).
    D a[3];
    for (int j = 0; j < 3; ++j) a[j] = dot3<S>(r[0][j], n0, r[1][j], n1, r[2][j], n2);
    // (a0 x + a1 y) + a2 * 1: the * 1 is exact, so it is left out.
    const D facing = S::add(S::add(S::mul(a[0], S::load(in.x_C + i)), S::mul(a[1], S::load(in.y_C + i))), a[2]);
    const D flip = S::and_(S::cmpgt(facing, zero), sign);
    // cos theta = |n . d| / |d| (|n . d| is |denom|: rotations keep dot products), clamped
    // to 1 (NaN -> 1, as std::min(1.0, ratio)); acos in double, where its ill-conditioning
    // at theta -> 0 stays below 1e-8 rad.
    const D norm = S::sqrt(S::add(S::add(S::load(in.x_sq + i), S::load(in.y_sq + i)), one));
    const D ratio = S::div(abs_denom, norm);
    const D c = blend<S>(S::cmplt(ratio, one), ratio, one);
    D p = S::mul(S::set1(kAcos[0]), c);
    for (int k = 1; k < 7; ++k) p = S::mul(S::add(p, S::set1(kAcos[k])), c);
    p = S::add(p, S::set1(kAcos[7]));
    const D incidence = S::mul(S::sqrt(S::sub(one, c)), p);
    // Not kept: all zero (and with the mask gives +0.0).
    S::storeFloats(out.depth + i, S::and_(keep, depth));
    S::storeFloats(out.n0 + i, S::and_(keep, S::xor_(a[0], flip)));
    S::storeFloats(out.n1 + i, S::and_(keep, S::xor_(a[1], flip)));
    S::storeFloats(out.n2 + i, S::and_(keep, S::xor_(a[2], flip)));
    S::storeFloats(out.incidence + i, S::and_(keep, incidence));
    S::store(out.keep + i, keep);
  }
}
