#pragma once
// Per-frame preprocessing shared by the TSDF integrators: depth range filtering, the
// angle of incidence from the depth image's local normal, and the per-pixel normalized
// sensor variance sigma_t^2 = (sigma_z(z, theta) / xi)^2 (eq 30, note 2).
#include <vector>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "perf_huge_pages.hpp"

namespace probgrasp::sensor {
class NoiseModel;
}

namespace probgrasp::fusion::detail {

struct PreparedFrame {
  int width = 0, height = 0;
  HugeVector<float> depth;     ///< metres; 0 = invalid or outside [min_depth, max_depth]
  HugeVector<float> sigma_sq;  ///< normalized sensor variance; NaN = rejected (empty when unused)
  HugeVector<float> scratch_x, scratch_y;  ///< back-projected x, y [m] (working buffers)
};

/// Incidence angle [rad] of pixel (u, v) from the back-projected points within `radius`
/// pixels along each image axis (least-squares tangents; neighbours whose depth differs by
/// more than max_jump_rel * z are ignored). Negative when no normal can be estimated.
double incidenceAngle(const float* depth, int width, int height, int u, int v, const Intrinsics& k,
                      double max_jump_rel, int radius);
double incidenceAngle(const std::vector<float>& depth, int width, int height, int u, int v, const Intrinsics& k,
                      double max_jump_rel, int radius);

/// Throws DataError (naming frame.source) when the depth image does not match k.
PreparedFrame prepareFrame(const DepthFrame& frame, const Intrinsics& k, double min_depth, double max_depth,
                           const sensor::NoiseModel* noise, double truncation, double max_incidence,
                           double max_jump_rel, int normal_radius_px);
/// The same into `out`, reusing its buffers (a fresh 5 MB per 640x480 frame costs page
/// faults that were a third of the preparation time here).
void prepareFrame(const DepthFrame& frame, const Intrinsics& k, double min_depth, double max_depth,
                  const sensor::NoiseModel* noise, double truncation, double max_incidence, double max_jump_rel,
                  int normal_radius_px, PreparedFrame& out);

}  // namespace probgrasp::fusion::detail
