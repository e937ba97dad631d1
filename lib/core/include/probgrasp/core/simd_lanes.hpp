#pragma once
// Lane types for kernels written once and compiled for several instruction sets (fusion's
// frame preparation and voxel updates, the renderer's shading, the stats kernels): a kernel
// is a template over a lane type L and uses only L's operations:
//   L::F      W floats (L::D: W doubles), masks are the same type with all bits set or clear
//   L::W      lanes per value
// Scalar (W = 1, plain float/double), Sse2 (W = 4 floats / 2 doubles, the x86-64 baseline)
// and, in a translation unit that includes simd_avx2_target.hpp first, Avx2 (W = 8 floats /
// 4 doubles). Every operation is one IEEE operation (no FMA:
// neither the baseline nor the avx2 target has it), so a kernel performs, lane by lane, the
// same float operations whatever L is, and its results are the same bits on every path.
//
// Everything here is in an unnamed namespace: the same names compiled for AVX2 in one
// translation unit and for SSE2 in another must not be merged by the linker, and kernel
// instantiations over these types get internal linkage too. Kernels included into an AVX2
// translation unit must not call inline functions with external linkage (std::, Eigen):
// the linker could pick their AVX2 copy for the baseline code.
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__AVX2__) || defined(PROBGRASP_SIMD_COMPILE_AVX2)
#define PROBGRASP_SIMD_HAVE_AVX2_LANES 1
#include <immintrin.h>
#endif

namespace probgrasp::simd {
namespace {

/// One lane: plain float / double; masks are values with all bits set, as in SSE.
struct Scalar {
  static constexpr int W = 1;   ///< floats per value
  static constexpr int WD = 1;  ///< doubles per value
  using F = float;
  using D = double;
  static uint32_t bits(F a) {
    uint32_t b;
    std::memcpy(&b, &a, sizeof b);
    return b;
  }
  static F fromBits(uint32_t b) {
    F a;
    std::memcpy(&a, &b, sizeof a);
    return a;
  }
  static uint64_t bits(D a) {
    uint64_t b;
    std::memcpy(&b, &a, sizeof b);
    return b;
  }
  static D fromBits(uint64_t b) {
    D a;
    std::memcpy(&a, &b, sizeof a);
    return a;
  }
  static F mask(bool m) { return fromBits(m ? ~uint32_t{0} : uint32_t{0}); }
  static D maskD(bool m) { return fromBits(m ? ~uint64_t{0} : uint64_t{0}); }
  // float
  static F load(const float* p) { return *p; }
  static void store(float* p, F a) { *p = a; }
  static F set1(float x) { return x; }
  static F add(F a, F b) { return a + b; }
  static F sub(F a, F b) { return a - b; }
  static F mul(F a, F b) { return a * b; }
  static F div(F a, F b) { return a / b; }
  static F sqrt(F a) { return std::sqrt(a); }
  /// min(a, b) = a < b ? a : b and max(a, b) = a > b ? a : b (minps / maxps: the second
  /// operand when unordered or equal).
  static F min(F a, F b) { return a < b ? a : b; }
  static F max(F a, F b) { return a > b ? a : b; }
  static F and_(F a, F b) { return fromBits(bits(a) & bits(b)); }
  static F andnot(F a, F b) { return fromBits(~bits(a) & bits(b)); }  ///< ~a & b
  static F or_(F a, F b) { return fromBits(bits(a) | bits(b)); }
  static F abs(F a) { return fromBits(bits(a) & 0x7fffffffu); }
  static F cmpgt(F a, F b) { return mask(a > b); }
  static F cmpge(F a, F b) { return mask(a >= b); }
  static F cmplt(F a, F b) { return mask(a < b); }
  static F cmple(F a, F b) { return mask(a <= b); }
  static F cmpeq(F a, F b) { return mask(a == b); }
  static F cmpnlt(F a, F b) { return mask(!(a < b)); }
  static F isnan(F a) { return mask(a != a); }
  static F isnum(F a) { return mask(a == a); }
  static bool any(F m) { return bits(m) != 0; }
  /// Bit k set where lane k of the mask is set.
  static int maskBits(F m) { return bits(m) != 0 ? 1 : 0; }
  /// Integer comparisons of W int32 at a and b, as a mask.
  static F cmpeqI(const int32_t* a, const int32_t* b) { return mask(*a == *b); }
  static F cmpleI(const int32_t* a, const int32_t* b) { return mask(*a <= *b); }
  /// The masks stored as uint32 (all bits set / clear).
  static F loadMask(const uint32_t* p) { return fromBits(*p); }
  static void storeMask(uint32_t* p, F m) { *p = bits(m); }
  /// img[floor(v) * width + floor(u)] for u, v >= 0 (truncation is the floor there).
  static F gather(const float* img, F u, F v, int width) {
    return img[static_cast<size_t>(static_cast<int32_t>(v)) * static_cast<size_t>(width) +
               static_cast<size_t>(static_cast<int32_t>(u))];
  }
  /// Lane k holds float(first + k).
  static F iota(int first) { return static_cast<float>(first); }
  // double
  static D loadD(const double* p) { return *p; }
  static D loadDFromFloat(const float* p) { return static_cast<double>(*p); }
  static void storeD(double* p, D a) { *p = a; }
  static D set1D(double x) { return x; }
  static D iotaD(int first) { return static_cast<double>(first); }
  static D addD(D a, D b) { return a + b; }
  static D subD(D a, D b) { return a - b; }
  static D mulD(D a, D b) { return a * b; }
  static D sqrtD(D a) { return std::sqrt(a); }
  static D minD(D a, D b) { return a < b ? a : b; }
  static D maxD(D a, D b) { return a > b ? a : b; }
  /// floor(x) for |x| < 2^31 (truncate, then one down where that rounded up).
  static D divD(D a, D b) { return a / b; }
  static D andD(D a, D b) { return fromBits(bits(a) & bits(b)); }
  static D andnotD(D a, D b) { return fromBits(~bits(a) & bits(b)); }  ///< ~a & b
  static D orD(D a, D b) { return fromBits(bits(a) | bits(b)); }
  static D xorD(D a, D b) { return fromBits(bits(a) ^ bits(b)); }
  static D cmpgtD(D a, D b) { return maskD(a > b); }
  static D cmpngtD(D a, D b) { return maskD(!(a > b)); }
  static D cmpltD(D a, D b) { return maskD(a < b); }
  static D cmpleD(D a, D b) { return maskD(a <= b); }
  /// Lane sum in lane order (((d0 + d1) + d2) + ...).
  static double sumD(D a) { return a; }
  /// The WD doubles rounded to float (round to nearest, as static_cast<float>) at p.
  static void storeDAsFloats(float* p, D a) { *p = static_cast<float>(a); }
  static D floorD(D x) {
    const double t = static_cast<double>(static_cast<int32_t>(x));
    return x < t ? t - 1.0 : t;
  }
  /// Truncating conversion of integral values into int32s.
  static void storeInt32(int32_t* p, D a) { *p = static_cast<int32_t>(a); }
};

#if defined(__SSE2__)
struct Sse2 {
  static constexpr int W = 4;
  static constexpr int WD = 2;
  using F = __m128;
  using D = __m128d;
  static F load(const float* p) { return _mm_loadu_ps(p); }
  static void store(float* p, F a) { _mm_storeu_ps(p, a); }
  static F set1(float x) { return _mm_set1_ps(x); }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F div(F a, F b) { return _mm_div_ps(a, b); }
  static F sqrt(F a) { return _mm_sqrt_ps(a); }
  static F min(F a, F b) { return _mm_min_ps(a, b); }
  static F max(F a, F b) { return _mm_max_ps(a, b); }
  static F and_(F a, F b) { return _mm_and_ps(a, b); }
  static F andnot(F a, F b) { return _mm_andnot_ps(a, b); }
  static F or_(F a, F b) { return _mm_or_ps(a, b); }
  static F abs(F a) { return _mm_and_ps(a, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff))); }
  static F cmpgt(F a, F b) { return _mm_cmpgt_ps(a, b); }
  static F cmpge(F a, F b) { return _mm_cmpge_ps(a, b); }
  static F cmplt(F a, F b) { return _mm_cmplt_ps(a, b); }
  static F cmple(F a, F b) { return _mm_cmple_ps(a, b); }
  static F cmpeq(F a, F b) { return _mm_cmpeq_ps(a, b); }
  static F cmpnlt(F a, F b) { return _mm_cmpnlt_ps(a, b); }
  static F isnan(F a) { return _mm_cmpunord_ps(a, a); }
  static F isnum(F a) { return _mm_cmpord_ps(a, a); }
  static bool any(F m) { return _mm_movemask_ps(m) != 0; }
  static int maskBits(F m) { return _mm_movemask_ps(m); }
  static __m128i loadI(const int32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
  static F cmpeqI(const int32_t* a, const int32_t* b) { return _mm_castsi128_ps(_mm_cmpeq_epi32(loadI(a), loadI(b))); }
  static F cmpleI(const int32_t* a, const int32_t* b) {
    return _mm_castsi128_ps(_mm_xor_si128(_mm_cmpgt_epi32(loadI(a), loadI(b)), _mm_set1_epi32(-1)));
  }
  static F loadMask(const uint32_t* p) {
    return _mm_castsi128_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  }
  static void storeMask(uint32_t* p, F m) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm_castps_si128(m)); }
  static F gather(const float* img, F u, F v, int width) {
    alignas(16) int32_t ui[4], vi[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(ui), _mm_cvttps_epi32(u));
    _mm_store_si128(reinterpret_cast<__m128i*>(vi), _mm_cvttps_epi32(v));
    const size_t w = static_cast<size_t>(width);
    auto at = [&](int k) { return img[static_cast<size_t>(vi[k]) * w + static_cast<size_t>(ui[k])]; };
    return _mm_setr_ps(at(0), at(1), at(2), at(3));
  }
  static F iota(int first) {
    const float f = static_cast<float>(first);
    return _mm_setr_ps(f, f + 1.f, f + 2.f, f + 3.f);  // exact for |first| < 2^24
  }
  static D loadD(const double* p) { return _mm_loadu_pd(p); }
  static D loadDFromFloat(const float* p) {
    return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
  }
  static void storeD(double* p, D a) { _mm_storeu_pd(p, a); }
  static D set1D(double x) { return _mm_set1_pd(x); }
  static D iotaD(int first) { return _mm_setr_pd(double(first), double(first) + 1.0); }
  static D addD(D a, D b) { return _mm_add_pd(a, b); }
  static D subD(D a, D b) { return _mm_sub_pd(a, b); }
  static D mulD(D a, D b) { return _mm_mul_pd(a, b); }
  static D sqrtD(D a) { return _mm_sqrt_pd(a); }
  static D minD(D a, D b) { return _mm_min_pd(a, b); }
  static D maxD(D a, D b) { return _mm_max_pd(a, b); }
  static D divD(D a, D b) { return _mm_div_pd(a, b); }
  static D andD(D a, D b) { return _mm_and_pd(a, b); }
  static D andnotD(D a, D b) { return _mm_andnot_pd(a, b); }
  static D orD(D a, D b) { return _mm_or_pd(a, b); }
  static D xorD(D a, D b) { return _mm_xor_pd(a, b); }
  static D cmpgtD(D a, D b) { return _mm_cmpgt_pd(a, b); }
  static D cmpngtD(D a, D b) { return _mm_cmpngt_pd(a, b); }
  static D cmpltD(D a, D b) { return _mm_cmplt_pd(a, b); }
  static D cmpleD(D a, D b) { return _mm_cmple_pd(a, b); }
  static double sumD(D a) { return _mm_cvtsd_f64(a) + _mm_cvtsd_f64(_mm_unpackhi_pd(a, a)); }
  static void storeDAsFloats(float* p, D a) { _mm_storel_pi(reinterpret_cast<__m64*>(p), _mm_cvtpd_ps(a)); }
  static D floorD(D x) {  // |x| < 2^31; SSE2 has no roundpd
    const D t = _mm_cvtepi32_pd(_mm_cvttpd_epi32(x));
    return _mm_sub_pd(t, _mm_and_pd(_mm_cmplt_pd(x, t), _mm_set1_pd(1.0)));
  }
  static void storeInt32(int32_t* p, D a) { _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm_cvttpd_epi32(a)); }
};
#endif

#if defined(PROBGRASP_SIMD_HAVE_AVX2_LANES)
struct Avx2 {
  static constexpr int W = 8;
  static constexpr int WD = 4;
  using F = __m256;
  using D = __m256d;
  static F load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, F a) { _mm256_storeu_ps(p, a); }
  static F set1(float x) { return _mm256_set1_ps(x); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static F and_(F a, F b) { return _mm256_and_ps(a, b); }
  static F andnot(F a, F b) { return _mm256_andnot_ps(a, b); }
  static F or_(F a, F b) { return _mm256_or_ps(a, b); }
  static F abs(F a) { return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))); }
  static F cmpgt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OS); }
  static F cmpge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OS); }
  static F cmplt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OS); }
  static F cmple(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LE_OS); }
  static F cmpeq(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
  static F cmpnlt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_NLT_US); }
  static F isnan(F a) { return _mm256_cmp_ps(a, a, _CMP_UNORD_Q); }
  static F isnum(F a) { return _mm256_cmp_ps(a, a, _CMP_ORD_Q); }
  static bool any(F m) { return _mm256_movemask_ps(m) != 0; }
  static int maskBits(F m) { return _mm256_movemask_ps(m); }
  static __m256i loadI(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static F cmpeqI(const int32_t* a, const int32_t* b) {
    return _mm256_castsi256_ps(_mm256_cmpeq_epi32(loadI(a), loadI(b)));
  }
  static F cmpleI(const int32_t* a, const int32_t* b) {
    return _mm256_castsi256_ps(_mm256_xor_si256(_mm256_cmpgt_epi32(loadI(a), loadI(b)), _mm256_set1_epi32(-1)));
  }
  static F loadMask(const uint32_t* p) {
    return _mm256_castsi256_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
  }
  static void storeMask(uint32_t* p, F m) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_castps_si256(m));
  }
  /// The index v * width + u in int32: the caller keeps width * height < 2^31.
  static F gather(const float* img, F u, F v, int width) {
    const __m256i idx =
        _mm256_add_epi32(_mm256_mullo_epi32(_mm256_cvttps_epi32(v), _mm256_set1_epi32(width)), _mm256_cvttps_epi32(u));
    return _mm256_i32gather_ps(img, idx, 4);
  }
  static F iota(int first) {
    const float f = static_cast<float>(first);
    return _mm256_add_ps(_mm256_set1_ps(f), _mm256_setr_ps(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f));
  }
  static D loadD(const double* p) { return _mm256_loadu_pd(p); }
  static D loadDFromFloat(const float* p) { return _mm256_cvtps_pd(_mm_loadu_ps(p)); }
  static void storeD(double* p, D a) { _mm256_storeu_pd(p, a); }
  static D set1D(double x) { return _mm256_set1_pd(x); }
  static D iotaD(int first) { return _mm256_add_pd(_mm256_set1_pd(double(first)), _mm256_setr_pd(0.0, 1.0, 2.0, 3.0)); }
  static D addD(D a, D b) { return _mm256_add_pd(a, b); }
  static D subD(D a, D b) { return _mm256_sub_pd(a, b); }
  static D mulD(D a, D b) { return _mm256_mul_pd(a, b); }
  static D sqrtD(D a) { return _mm256_sqrt_pd(a); }
  static D minD(D a, D b) { return _mm256_min_pd(a, b); }
  static D maxD(D a, D b) { return _mm256_max_pd(a, b); }
  static D divD(D a, D b) { return _mm256_div_pd(a, b); }
  static D andD(D a, D b) { return _mm256_and_pd(a, b); }
  static D andnotD(D a, D b) { return _mm256_andnot_pd(a, b); }
  static D orD(D a, D b) { return _mm256_or_pd(a, b); }
  static D xorD(D a, D b) { return _mm256_xor_pd(a, b); }
  static D cmpgtD(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static D cmpngtD(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NGT_UQ); }
  static D cmpltD(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static D cmpleD(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
  static double sumD(D a) {
    alignas(32) double d[4];
    _mm256_store_pd(d, a);
    return ((d[0] + d[1]) + d[2]) + d[3];
  }
  static void storeDAsFloats(float* p, D a) { _mm_storeu_ps(p, _mm256_cvtpd_ps(a)); }
  static D floorD(D x) { return _mm256_floor_pd(x); }
  static void storeInt32(int32_t* p, D a) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm256_cvttpd_epi32(a)); }
};
#endif

/// mask ? a : b, lane by lane.
template <class L>
inline typename L::F select(typename L::F mask, typename L::F a, typename L::F b) {
  return L::or_(L::and_(mask, a), L::andnot(mask, b));
}

/// mask ? a : b for double lanes.
template <class L>
inline typename L::D selectD(typename L::D mask, typename L::D a, typename L::D b) {
  return L::orD(L::andD(mask, a), L::andnotD(mask, b));
}

/// The float (L::F) or double (L::D) operations of lane type L under one set of names, so
/// that the lane value below and kernels generic in their precision are written once.
template <class L, typename Real>
struct Precision;
template <class L>
struct Precision<L, float> {
  using V = typename L::F;
  static constexpr int W = L::W;
  static V load(const float* p) { return L::load(p); }
  static void store(float* p, V a) { L::store(p, a); }
  static V set1(float x) { return L::set1(x); }
  static V add(V a, V b) { return L::add(a, b); }
  static V sub(V a, V b) { return L::sub(a, b); }
  static V mul(V a, V b) { return L::mul(a, b); }
  static V div(V a, V b) { return L::div(a, b); }
  static V max(V a, V b) { return L::max(a, b); }
};
template <class L>
struct Precision<L, double> {
  using V = typename L::D;
  static constexpr int W = L::WD;
  static V load(const double* p) { return L::loadD(p); }
  static void store(double* p, V a) { L::storeD(p, a); }
  static V set1(double x) { return L::set1D(x); }
  static V add(V a, V b) { return L::addD(a, b); }
  static V sub(V a, V b) { return L::subD(a, b); }
  static V mul(V a, V b) { return L::mulD(a, b); }
  static V div(V a, V b) { return L::divD(a, b); }
  static V max(V a, V b) { return L::maxD(a, b); }
};

/// A lane value (W floats, or WD doubles with Real = double) with arithmetic operators, so
/// that formula templates written for a scalar Real (fusion/probabilistic_update.hpp) run on
/// lanes unchanged: `Real(1)` broadcasts, + - * / are one lane operation each, maxZero is
/// max(x, 0) as std::max.
template <class L, typename Real = float>
struct Lanes {
  using P = Precision<L, Real>;
  typename P::V v;
  Lanes() = default;
  Lanes(Real x) : v(P::set1(x)) {}  // NOLINT(google-explicit-constructor): Real(1) in formulas
  static Lanes of(typename P::V x) {
    Lanes r;
    r.v = x;
    return r;
  }
  friend Lanes operator+(Lanes a, Lanes b) { return of(P::add(a.v, b.v)); }
  friend Lanes operator-(Lanes a, Lanes b) { return of(P::sub(a.v, b.v)); }
  friend Lanes operator*(Lanes a, Lanes b) { return of(P::mul(a.v, b.v)); }
  friend Lanes operator/(Lanes a, Lanes b) { return of(P::div(a.v, b.v)); }
  Lanes& operator+=(Lanes b) { return *this = *this + b; }
  /// std::max(x, 0) = (x < 0) ? 0 : x; max(0, x) = (0 > x) ? 0 : x: the same for every x.
  friend Lanes maxZero(Lanes x) { return of(P::max(P::set1(Real(0)), x.v)); }
};

}  // namespace
}  // namespace probgrasp::simd
