#include "frame_prep.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Core>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// AVX (8 floats) chosen at run time where the CPU has it: the build keeps the default
// x86-64 flags (CI runs on another machine), only the functions marked target("avx") use it.
#if defined(__x86_64__) && defined(__GNUC__)
#define PROBGRASP_AVX_DISPATCH 1
#include <immintrin.h>
#else
#define PROBGRASP_AVX_DISPATCH 0
#endif

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::fusion::detail {
namespace {

/// Back-projected points of a depth image (eq 1 in float). Both accessors give bit-identical
/// coordinates: `Direct` computes them per call (the per-pixel API), `Cached` reads them
/// from images made once per frame (prepareFrame).
struct DirectPoints {
  const float* z;
  int width;
  float cx, cy, ifx, ify;
  float x(int u, int /*v*/, size_t i) const { return (static_cast<float>(u) - cx) * ifx * z[i]; }
  float y(int /*u*/, int v, size_t i) const { return (static_cast<float>(v) - cy) * ify * z[i]; }
};
struct CachedPoints {
  const float* z;
  const float* xs;
  const float* ys;
  float x(int, int, size_t i) const { return xs[i]; }
  float y(int, int, size_t i) const { return ys[i]; }
};

/// Least-squares tangent along one image axis over offsets j in [-r, r] (see
/// incidenceAngle): t = sum_j j (P_j - P_0) over the usable neighbours. Unusable
/// neighbours (outside, no depth, depth jump) contribute exactly 0, branch-free in the
/// image interior (kChecked = false needs the whole window inside the image).
template <bool kChecked, typename Points>
inline bool tangent(const Points& pts, int width, int height, int u, int v, int du, int dv, int radius,
                    float z, const Eigen::Vector3f& p, float jump, Eigen::Vector3f& t) {
  t.setZero();
  int used = 0;
  const ptrdiff_t stride = du + static_cast<ptrdiff_t>(dv) * width;
  const size_t i0 = static_cast<size_t>(v) * width + u;
  for (int j = -radius; j <= radius; ++j) {
    if (j == 0) continue;
    const int uu = u + j * du, vv = v + j * dv;
    if (kChecked && (uu < 0 || vv < 0 || uu >= width || vv >= height)) continue;
    const size_t i = static_cast<size_t>(static_cast<ptrdiff_t>(i0) + j * stride);
    const float zz = pts.z[i];
    const bool ok = (zz > 0) && !(std::abs(zz - z) > jump);  // gap or depth discontinuity
    used += ok;
    const float w = ok ? static_cast<float>(j) : 0.f;  // 0 * finite adds exactly nothing
    t += w * (Eigen::Vector3f(pts.x(uu, vv, i), pts.y(uu, vv, i), zz) - p);
  }
  return used > 0;
}

/// cos(theta) between the ray to p and the normal dx x dy; -1 when the normal is degenerate.
/// Written out (left-to-right sums, no FMA) so that RowTangents::compute computes exactly
/// the same floats 4 pixels at a time.
inline float cosFromTangents(const Eigen::Vector3f& dx, const Eigen::Vector3f& dy, const Eigen::Vector3f& p) {
  const float n0 = dx[1] * dy[2] - dx[2] * dy[1];
  const float n1 = dx[2] * dy[0] - dx[0] * dy[2];
  const float n2 = dx[0] * dy[1] - dx[1] * dy[0];
  const float nn = std::sqrt((n0 * n0 + n1 * n1) + n2 * n2);
  if (!(nn > 0)) return -1.f;
  const float dot = (n0 * p[0] + n1 * p[1]) + n2 * p[2];
  const float pn = std::sqrt((p[0] * p[0] + p[1] * p[1]) + p[2] * p[2]);
  return std::min(1.f, std::abs(dot) / (nn * pn));
}

/// cos(theta) of pixel (u, v) (depth z > 0): the angle between its ray and the normal
/// dx x dy of the two tangents. Negative when no normal can be estimated.
template <bool kChecked, typename Points>
inline float incidenceCos(const Points& pts, int width, int height, int u, int v, float z, const Eigen::Vector3f& p,
                          float jump, int radius) {
  Eigen::Vector3f dx, dy;
  if (!tangent<kChecked>(pts, width, height, u, v, 1, 0, radius, z, p, jump, dx) ||
      !tangent<kChecked>(pts, width, height, u, v, 0, 1, radius, z, p, jump, dy))
    return -1.f;
  return cosFromTangents(dx, dy, p);
}

#if PROBGRASP_AVX_DISPATCH
bool haveAvx() {
  static const bool yes = __builtin_cpu_supports("avx");  // CPU and OS (XSAVE) support
  return yes;
}

/// RowTangents::computeR's 4-pixel SSE2 loop 8 pixels at a time, the same operations in
/// the same order (target "avx" has no FMA, so nothing is contracted): bit-identical.
/// Fills cos[u] for u = u0, u0 + 8, ... while u + 8 <= w - r; returns the first u left.
template <int kR>
__attribute__((target("avx"))) int cosRowAvx(const float* Z, const float* X, const float* Y, int w, int r_run,
                                              float jump_rel, float* cos, int u0) {
  const int r = kR > 0 ? kR : r_run;
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.f), minus1 = _mm256_set1_ps(-1.f),
               jr = _mm256_set1_ps(jump_rel), absmask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  int u = u0;
  for (; u + 8 <= w - r; u += 8) {
    const __m256 z = _mm256_loadu_ps(Z + u), X0 = _mm256_loadu_ps(X + u), Y0 = _mm256_loadu_ps(Y + u);
    const __m256 jump = _mm256_mul_ps(jr, z);
    __m256 t[2][3], used[2];
    for (int axis = 0; axis < 2; ++axis) {
      const ptrdiff_t stride = axis == 0 ? 1 : w;
      __m256 t0 = zero, t1 = zero, t2 = zero, n = zero;
      for (int j = -r; j <= r; ++j) {
        if (j == 0) continue;
        const ptrdiff_t o = u + j * stride;
        const __m256 zz = _mm256_loadu_ps(Z + o);
        const __m256 ok = _mm256_and_ps(_mm256_cmp_ps(zz, zero, _CMP_GT_OS),
                                        _mm256_cmp_ps(_mm256_and_ps(_mm256_sub_ps(zz, z), absmask), jump, _CMP_LE_OS));
        n = _mm256_add_ps(n, _mm256_and_ps(ok, one));
        const __m256 wgt = _mm256_and_ps(ok, _mm256_set1_ps(static_cast<float>(j)));
        t0 = _mm256_add_ps(t0, _mm256_mul_ps(wgt, _mm256_sub_ps(_mm256_loadu_ps(X + o), X0)));
        t1 = _mm256_add_ps(t1, _mm256_mul_ps(wgt, _mm256_sub_ps(_mm256_loadu_ps(Y + o), Y0)));
        t2 = _mm256_add_ps(t2, _mm256_mul_ps(wgt, _mm256_sub_ps(zz, z)));
      }
      t[axis][0] = t0, t[axis][1] = t1, t[axis][2] = t2, used[axis] = n;
    }
    const __m256 x0 = t[0][0], x1 = t[0][1], x2 = t[0][2], y0 = t[1][0], y1 = t[1][1], y2 = t[1][2];
    const __m256 n0 = _mm256_sub_ps(_mm256_mul_ps(x1, y2), _mm256_mul_ps(x2, y1));
    const __m256 n1 = _mm256_sub_ps(_mm256_mul_ps(x2, y0), _mm256_mul_ps(x0, y2));
    const __m256 n2 = _mm256_sub_ps(_mm256_mul_ps(x0, y1), _mm256_mul_ps(x1, y0));
    const __m256 nn = _mm256_sqrt_ps(
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(n0, n0), _mm256_mul_ps(n1, n1)), _mm256_mul_ps(n2, n2)));
    const __m256 dot =
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(n0, X0), _mm256_mul_ps(n1, Y0)), _mm256_mul_ps(n2, z));
    const __m256 pn = _mm256_sqrt_ps(
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(X0, X0), _mm256_mul_ps(Y0, Y0)), _mm256_mul_ps(z, z)));
    const __m256 c = _mm256_min_ps(_mm256_div_ps(_mm256_and_ps(dot, absmask), _mm256_mul_ps(nn, pn)), one);
    const __m256 ok = _mm256_and_ps(_mm256_cmp_ps(nn, zero, _CMP_GT_OS),
                                    _mm256_and_ps(_mm256_cmp_ps(used[0], zero, _CMP_GT_OS),
                                                  _mm256_cmp_ps(used[1], zero, _CMP_GT_OS)));
    _mm256_storeu_ps(cos + u, _mm256_or_ps(_mm256_and_ps(ok, c), _mm256_andnot_ps(ok, minus1)));
  }
  return u;
}
#endif

/// cos theta of every pixel of an interior row v (r <= v < h - r) for u in [r, w - r):
/// per pixel the operations of tangent<> (j ascending, unusable neighbours adding exactly
/// 0) and cosFromTangents in the same order, hence bit-identical to incidenceCos. 4 pixels
/// per SSE2 instruction (the x86-64 baseline), both tangents and the neighbour counts kept
/// in registers over the whole window, so that each neighbour is loaded once and nothing
/// but the cosine is stored (one pass instead of 4r passes over 8 row buffers).
struct RowTangents {
  std::vector<float> cos_theta;  // per pixel; -1 without a normal
  void compute(const CachedPoints& pts, int w, int v, int r, float jump_rel) {
    // the window loop unrolled for the usual radii (the default is 3 px)
    switch (r) {
      case 2: return computeR<2>(pts, w, v, r, jump_rel);
      case 3: return computeR<3>(pts, w, v, r, jump_rel);
      case 4: return computeR<4>(pts, w, v, r, jump_rel);
      default: return computeR<0>(pts, w, v, r, jump_rel);
    }
  }
  /// kR > 0: the radius as a compile-time constant (must equal r); 0: r at run time.
  template <int kR>
  void computeR(const CachedPoints& pts, int w, int v, int r_run, float jump_rel) {
    const int r = kR > 0 ? kR : r_run;
    cos_theta.assign(static_cast<size_t>(w), -1.f);
    const size_t row = static_cast<size_t>(v) * w;
    const float* Z = pts.z + row;
    const float* X = pts.xs + row;
    const float* Y = pts.ys + row;
    int u = r;
#if PROBGRASP_AVX_DISPATCH
    if (haveAvx()) u = cosRowAvx<kR>(Z, X, Y, w, r, jump_rel, cos_theta.data(), u);
#endif
#if defined(__SSE2__)
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f), minus1 = _mm_set1_ps(-1.f),
                 jr = _mm_set1_ps(jump_rel), absmask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    for (; u + 4 <= w - r; u += 4) {
      const __m128 z = _mm_loadu_ps(Z + u), X0 = _mm_loadu_ps(X + u), Y0 = _mm_loadu_ps(Y + u);
      const __m128 jump = _mm_mul_ps(jr, z);
      __m128 t[2][3], used[2];
      for (int axis = 0; axis < 2; ++axis) {
        const ptrdiff_t stride = axis == 0 ? 1 : w;
        __m128 t0 = zero, t1 = zero, t2 = zero, n = zero;
        for (int j = -r; j <= r; ++j) {
          if (j == 0) continue;
          const ptrdiff_t o = u + j * stride;
          const __m128 zz = _mm_loadu_ps(Z + o);
          const __m128 ok =
              _mm_and_ps(_mm_cmpgt_ps(zz, zero), _mm_cmple_ps(_mm_and_ps(_mm_sub_ps(zz, z), absmask), jump));
          n = _mm_add_ps(n, _mm_and_ps(ok, one));
          const __m128 wgt = _mm_and_ps(ok, _mm_set1_ps(static_cast<float>(j)));
          t0 = _mm_add_ps(t0, _mm_mul_ps(wgt, _mm_sub_ps(_mm_loadu_ps(X + o), X0)));
          t1 = _mm_add_ps(t1, _mm_mul_ps(wgt, _mm_sub_ps(_mm_loadu_ps(Y + o), Y0)));
          t2 = _mm_add_ps(t2, _mm_mul_ps(wgt, _mm_sub_ps(zz, z)));
        }
        t[axis][0] = t0, t[axis][1] = t1, t[axis][2] = t2, used[axis] = n;
      }
      // cosFromTangents(dx, dy, p), operation by operation
      const __m128 x0 = t[0][0], x1 = t[0][1], x2 = t[0][2], y0 = t[1][0], y1 = t[1][1], y2 = t[1][2];
      const __m128 n0 = _mm_sub_ps(_mm_mul_ps(x1, y2), _mm_mul_ps(x2, y1));
      const __m128 n1 = _mm_sub_ps(_mm_mul_ps(x2, y0), _mm_mul_ps(x0, y2));
      const __m128 n2 = _mm_sub_ps(_mm_mul_ps(x0, y1), _mm_mul_ps(x1, y0));
      const __m128 nn =
          _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(n0, n0), _mm_mul_ps(n1, n1)), _mm_mul_ps(n2, n2)));
      const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(n0, X0), _mm_mul_ps(n1, Y0)), _mm_mul_ps(n2, z));
      const __m128 pn = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(X0, X0), _mm_mul_ps(Y0, Y0)), _mm_mul_ps(z, z)));
      const __m128 c = _mm_min_ps(_mm_div_ps(_mm_and_ps(dot, absmask), _mm_mul_ps(nn, pn)), one);
      const __m128 ok = _mm_and_ps(_mm_cmpgt_ps(nn, zero),
                                   _mm_and_ps(_mm_cmpgt_ps(used[0], zero), _mm_cmpgt_ps(used[1], zero)));
      _mm_storeu_ps(cos_theta.data() + u, _mm_or_ps(_mm_and_ps(ok, c), _mm_andnot_ps(ok, minus1)));
    }
#endif
    for (; u < w - r; ++u) {
      const float z = Z[u];
      Eigen::Vector3f t[2];
      float used[2];
      for (int axis = 0; axis < 2; ++axis) {
        const ptrdiff_t stride = axis == 0 ? 1 : w;
        float t0 = 0.f, t1 = 0.f, t2 = 0.f, n = 0.f;
        for (int j = -r; j <= r; ++j) {
          if (j == 0) continue;
          const ptrdiff_t o = u + j * stride;
          const float zz = Z[o];
          // Depths are finite here (prepareFrame filters them), so <= is !(>) of tangent<>.
          const bool ok = (zz > 0.f) && (std::abs(zz - z) <= jump_rel * z);
          n += ok ? 1.f : 0.f;
          const float wgt = ok ? static_cast<float>(j) : 0.f;  // 0 for unusable neighbours: adds exactly nothing
          t0 += wgt * (X[o] - X[u]);
          t1 += wgt * (Y[o] - Y[u]);
          t2 += wgt * (zz - z);
        }
        t[axis] = Eigen::Vector3f(t0, t1, t2);
        used[axis] = n;
      }
      if (used[0] > 0.f && used[1] > 0.f)
        cos_theta[static_cast<size_t>(u)] = cosFromTangents(t[0], t[1], Eigen::Vector3f(X[u], Y[u], z));
    }
  }
};

/// acos on [0, 1] (Abramowitz & Stegun 4.4.46): |error| <= 2e-8 rad, far below what the
/// float cosine it is given carries (at c = 1 - 6e-8 a 1-ulp error in c moves theta by
/// 3e-4 rad), and several times cheaper than libm's acos/acosf (measured in bench_fusion).
inline double acosUnit(double c) {
  const double p = ((((((-0.0012624911 * c + 0.0066700901) * c - 0.0170881256) * c + 0.0308918810) * c -
                       0.0501743046) * c + 0.0889789874) * c - 0.2145988016) * c + 1.5707963050;
  return std::sqrt(1.0 - c) * p;
}

/// acosUnit of n values, 2 per SSE2 instruction (the same double operations in the same
/// order, so bit-identical; GCC does not vectorize std::sqrt without -fno-math-errno).
inline void acosUnitBatch(const double* c, size_t n, double* out) {
  size_t i = 0;
#if defined(__SSE2__)
  auto k = [](double x) { return _mm_set1_pd(x); };
  for (; i + 2 <= n; i += 2) {
    const __m128d x = _mm_loadu_pd(c + i);
    __m128d p = _mm_add_pd(_mm_mul_pd(k(-0.0012624911), x), k(0.0066700901));
    p = _mm_sub_pd(_mm_mul_pd(p, x), k(0.0170881256));
    p = _mm_add_pd(_mm_mul_pd(p, x), k(0.0308918810));
    p = _mm_sub_pd(_mm_mul_pd(p, x), k(0.0501743046));
    p = _mm_add_pd(_mm_mul_pd(p, x), k(0.0889789874));
    p = _mm_sub_pd(_mm_mul_pd(p, x), k(0.2145988016));
    p = _mm_add_pd(_mm_mul_pd(p, x), k(1.5707963050));
    _mm_storeu_pd(out + i, _mm_mul_pd(_mm_sqrt_pd(_mm_sub_pd(k(1.0), x)), p));
  }
#endif
  for (; i < n; ++i) out[i] = acosUnit(c[i]);
}

/// The valid pixels of one row with a normal: index, depth, cos theta; then theta and
/// sigma (working buffers, reused row to row).
struct RowSigma {
  std::vector<size_t> index;
  std::vector<double> z, cos, theta, sigma;
  size_t n = 0;
  void reset(int width) {
    const size_t w = static_cast<size_t>(width);
    if (index.size() < w) {
      index.resize(w);
      for (auto* a : {&z, &cos, &theta, &sigma}) a->resize(w);
    }
    n = 0;
  }
  void push(size_t i, float zz, float c) {
    index[n] = i;
    z[n] = zz;
    cos[n] = c;
    ++n;
  }
};

}  // namespace

double incidenceAngle(const std::vector<float>& depth, int width, int height, int u, int v, const Intrinsics& k,
                      double max_jump_rel, int radius) {
  return incidenceAngle(depth.data(), width, height, u, v, k, max_jump_rel, radius);
}

double incidenceAngle(const float* depth, int width, int height, int u, int v, const Intrinsics& k,
                      double max_jump_rel, int radius) {
  const float* d = depth;
  const float z = d[static_cast<size_t>(v) * width + u];
  if (!(z > 0)) return -1;
  // Least-squares tangent along each image axis over offsets j in [-r, r]: the slope of
  // the back-projected points against j is sum_j j (P_j - P_0) / sum_j j^2 (the scale does
  // not matter for the normal's direction). With depth noise sigma and pixel footprint s,
  // a +-1 px difference has slope noise ~ sigma / s (0.5 rad for the Ensenso at 0.5 m);
  // the window reduces it by about r^1.5, which is what makes theta usable (note 4).
  const DirectPoints pts{d, width, static_cast<float>(k.cx), static_cast<float>(k.cy), static_cast<float>(1.0 / k.fx),
                         static_cast<float>(1.0 / k.fy)};
  const size_t i = static_cast<size_t>(v) * width + u;
  const Eigen::Vector3f p(pts.x(u, v, i), pts.y(u, v, i), z);
  const float c = incidenceCos<true>(pts, width, height, u, v, z, p, static_cast<float>(max_jump_rel) * z, radius);
  if (c < 0) return -1;
  return acosUnit(c);
}

PreparedFrame prepareFrame(const DepthFrame& frame, const Intrinsics& k, double min_depth, double max_depth,
                           const sensor::NoiseModel* noise, double truncation, double max_incidence,
                           double max_jump_rel, int normal_radius_px) {
  PreparedFrame f;
  prepareFrame(frame, k, min_depth, max_depth, noise, truncation, max_incidence, max_jump_rel, normal_radius_px, f);
  return f;
}

void prepareFrame(const DepthFrame& frame, const Intrinsics& k, double min_depth, double max_depth,
                  const sensor::NoiseModel* noise, double truncation, double max_incidence, double max_jump_rel,
                  int normal_radius_px, PreparedFrame& f) {
  if (frame.depth.width() != k.width || frame.depth.height() != k.height)
    throwDataError(frame.source.empty() ? "frame " + std::to_string(frame.index) : frame.source, "depth",
                   "image is " + std::to_string(frame.depth.width()) + "x" + std::to_string(frame.depth.height()) +
                       " but the intrinsics say " + std::to_string(k.width) + "x" + std::to_string(k.height));
  f.width = k.width;
  f.height = k.height;
  f.depth.resize(frame.depth.size());
  const float* src = frame.depth.data();
  for (size_t i = 0; i < f.depth.size(); ++i) {
    const float z = src[i];
    f.depth[i] = (std::isfinite(z) && z >= min_depth && z <= max_depth) ? z : 0.f;
  }
  if (noise) {
    f.sigma_sq.assign(f.depth.size(), std::numeric_limits<float>::quiet_NaN());  // reuses the buffer
    const double inv_xi = 1.0 / truncation;
    const int w = f.width, h = f.height, r = normal_radius_px;
    // Back-projected x, y once per frame (the same float expressions as incidenceAngle),
    // instead of 4r times per pixel.
    HugeVector<float>& xs = f.scratch_x;
    HugeVector<float>& ys = f.scratch_y;
    xs.resize(f.depth.size());
    ys.resize(f.depth.size());
    const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
    const float ifx = static_cast<float>(1.0 / k.fx), ify = static_cast<float>(1.0 / k.fy);
    const DirectPoints direct{f.depth.data(), w, cx, cy, ifx, ify};
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        xs[i] = direct.x(u, v, i);
        ys[i] = direct.y(u, v, i);
      }
    const CachedPoints pts{f.depth.data(), xs.data(), ys.data()};
    const float jump_rel = static_cast<float>(max_jump_rel);
    parallelForChunks(static_cast<size_t>(h), 16, [&](size_t v0, size_t v1) {
      RowTangents rt;
      RowSigma rs;
      for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v) {
        const bool rows_inside = v >= r && v + r < h && w > 2 * r;
        if (rows_inside) rt.compute(pts, w, v, r, jump_rel);
        // cos theta of the row's valid pixels, then theta and sigma of all of them in one
        // batch (vectorized acos and noise model, one virtual call per row)
        rs.reset(w);
        for (int u = 0; u < w; ++u) {
          const size_t i = static_cast<size_t>(v) * w + u;
          const float z = f.depth[i];
          if (!(z > 0)) continue;  // invalid pixels need no normal
          float c;
          if (rows_inside && u >= r && u + r < w) {
            c = rt.cos_theta[static_cast<size_t>(u)];
          } else {
            const Eigen::Vector3f p(xs[i], ys[i], z);
            c = incidenceCos<true>(pts, w, h, u, v, z, p, jump_rel * z, r);
          }
          if (c < 0) continue;
          rs.push(i, z, c);
        }
        const size_t n = rs.n;
        acosUnitBatch(rs.cos.data(), n, rs.theta.data());
        noise->sigmaBatch(rs.z.data(), rs.theta.data(), n, rs.sigma.data());
        for (size_t j = 0; j < n; ++j) {
          if (rs.theta[j] > max_incidence) continue;  // rejected (3.3.2: > 85 deg)
          const double s = rs.sigma[j] * inv_xi;
          if (std::isfinite(s) && s > 0) f.sigma_sq[rs.index[j]] = static_cast<float>(s * s);
        }
      }
    });
  } else {
    f.sigma_sq.clear();
  }
}

}  // namespace probgrasp::fusion::detail
