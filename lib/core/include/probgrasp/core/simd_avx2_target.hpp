#pragma once
// Include FIRST in a translation unit that compiles lane kernels for AVX2 (see
// cpu_dispatch.hpp); guard the unit's code with `#if PROBGRASP_SIMD_AVX2_TU`. Every
// function defined after this header is compiled for AVX2 (without FMA, so nothing is
// contracted and the lanes round as the baseline does). The standard headers the lane
// types need are included before the switch, so that their inline functions stay baseline
// code should the compiler emit them out of line.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "probgrasp/core/cpu_dispatch.hpp"

#if PROBGRASP_SIMD_AVX2_TU
#pragma GCC target("avx2")
// Functions passing __m256 by value are all internal to the unit (simd_lanes.hpp), so the
// baseline-ABI warning about them does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
/// GCC does not define __AVX2__ after the pragma in C++: simd_lanes.hpp looks at this.
#define PROBGRASP_SIMD_COMPILE_AVX2 1
#include <immintrin.h>
#endif
