#pragma once
// Private to frame preparation: the per-row kernels of frame_prep_kernel.hpp behind plain
// function pointers, one table per instruction set (frame_prep_kernels.cpp: scalar and
// SSE2; frame_prep_avx2.cpp: AVX2). Plain types only: this header is also compiled for AVX2.
#include <cstddef>

#include "probgrasp/core/cpu_dispatch.hpp"

namespace probgrasp::fusion::detail {

/// One interior image row v (radius <= v < height - radius): depth and back-projected x, y
/// [m] images at the row's first pixel, the image width (the row stride) and the window.
struct CosRowInput {
  const float* z;
  const float* x;
  const float* y;
  int width;
  int radius;      ///< normal window +-radius px along each axis
  float jump_rel;  ///< neighbours with |z' - z| > jump_rel z are ignored
};

struct FramePrepKernels {
  /// cos theta of the pixels u in [radius, width - radius) (-1 without a normal) into cos[u].
  void (*cosRow)(const CosRowInput& row, float* cos);
  /// acos of n values in [0, 1] (Abramowitz & Stegun 4.4.46).
  void (*acosUnit)(const double* c, size_t n, double* out);
};

/// The kernels of `level` (at most the CPU's: simdLevel() or lower).
FramePrepKernels framePrepKernels(SimdLevel level);
#if PROBGRASP_SIMD_AVX2_TU
FramePrepKernels framePrepKernelsAvx2();
#endif

}  // namespace probgrasp::fusion::detail
