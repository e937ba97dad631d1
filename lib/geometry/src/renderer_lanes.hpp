#pragma once
// Private to the renderer: the inputs and outputs of the shading arithmetic for up to 16
// hit pixels, structure of arrays. Plain structs and nothing else, because this header is
// also compiled for AVX2 (renderer_shade_avx2.cpp) and must not bring inline functions
// that the linker could share with the baseline code.
#include <cstdint>

#include "probgrasp/core/cpu_dispatch.hpp"

namespace probgrasp::geometry::detail {

constexpr int kLanes = 16;

/// What the arithmetic needs of the frame.
struct LaneFrame {
  double R[3][3];  ///< R_W_C
  double o[3];     ///< camera centre in world
  double max_depth;
};

/// Per hit lane; lanes past the count are padded with zeros (finite results, not stored).
struct LaneInputs {
  alignas(32) double n0[kLanes], n1[kLanes], n2[kLanes], pd[kLanes];  ///< hit plane n . x = pd
  alignas(32) double t[kLanes];                                       ///< Embree's float t
  alignas(32) double dx[kLanes], dy[kLanes], dz[kLanes];              ///< world ray direction
  alignas(32) double x_C[kLanes], y_C[kLanes];                        ///< camera ray direction (z = 1)
  alignas(32) double x_sq[kLanes], y_sq[kLanes];                      ///< their squares
};

/// Per lane; lanes whose depth is not in (0, max_depth] hold the miss values (0) and keep = 0.
struct LaneOutputs {
  alignas(32) float depth[kLanes], n0[kLanes], n1[kLanes], n2[kLanes], incidence[kLanes];
  alignas(32) double keep[kLanes];  ///< all-ones bit pattern where kept
};

/// The arithmetic for lanes [0, count) (count rounded up to 4; the padding must be set),
/// one instantiation per instruction set (renderer_shade_kernel.hpp).
using ShadeLanes = void (*)(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out);
void shadeLanesScalar(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out);
void shadeLanesSse2(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out);
#if PROBGRASP_SIMD_AVX2_TU
void shadeLanesAvx2(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out);
#endif
/// The instantiation for `level` (core/cpu_dispatch: simdLevel()); SSE2 where the build
/// has no AVX2 unit, scalar where it has no SSE2.
ShadeLanes shadeLanesFor(SimdLevel level);

}  // namespace probgrasp::geometry::detail
