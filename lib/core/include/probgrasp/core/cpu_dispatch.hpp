#pragma once
// Run-time choice of the SIMD instruction set, in one place for every module. The build
// keeps the default x86-64 flags (SSE2; CI and users run other machines); kernels written
// once over a lane type (simd_lanes.hpp) are compiled a second time in a translation unit
// that starts with `#pragma GCC target("avx2")` (PROBGRASP_SIMD_AVX2_TU says whether the
// compiler can), and the caller picks the instantiation with simdLevel().
//
// simdLevel() is what the CPU and OS support (AVX2 needs the XSAVE-enabled ymm state),
// capped by the environment variable PROBGRASP_SIMD=scalar|sse2|avx2 (tests and benches
// use it to run the other paths; an unknown value is ignored with a warning).
#include <string>

/// Whether AVX2 translation units can be built (GCC on x86-64: `#pragma GCC target`).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PROBGRASP_SIMD_AVX2_TU 1
#else
#define PROBGRASP_SIMD_AVX2_TU 0
#endif

namespace probgrasp {

enum class SimdLevel { Scalar = 0, Sse2 = 1, Avx2 = 2 };

/// The CPU's level (detected once), capped by PROBGRASP_SIMD and by setSimdLevelCap().
/// Kernels are picked with it per call (a frame, a batch), not once per process.
SimdLevel simdLevel();
/// Caps simdLevel() at `cap` for the whole process (tests and benches run every path with
/// it; cpuSimdLevel() lifts the cap). Not for use while other threads pick kernels.
void setSimdLevelCap(SimdLevel cap);
/// The CPU's level without the environment cap.
SimdLevel cpuSimdLevel();
/// "scalar", "sse2", "avx2".
std::string simdLevelName(SimdLevel level);

}  // namespace probgrasp
