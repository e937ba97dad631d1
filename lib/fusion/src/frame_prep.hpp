#pragma once
// Per-frame preprocessing shared by the TSDF integrators: depth range filtering, the
// angle of incidence from the depth image's local normal, and the per-pixel normalized
// sensor variance sigma_t^2 = (sigma_z(z, theta) / xi)^2 (eq 30, note 2).
#include "perf_huge_pages.hpp"
#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/fusion/pixel_mask.hpp"

namespace probgrasp::sensor {
class NoiseModel;
}

namespace probgrasp::fusion {
struct FusionParams;
}

namespace probgrasp::fusion::detail {

struct PreparedFrame {
  int width = 0, height = 0;
  HugeVector<float> depth;     ///< metres; 0 = invalid or outside [min_depth, max_depth]
  HugeVector<float> sigma_sq;  ///< normalized sensor variance; NaN = rejected (empty when unused)
  PixelCounts counts;          ///< this frame's pixels: fused and cut per reason
  /// Working buffers: depth and back-projected x, y [m] with a border of normal-window
  /// width of zero depth (so that every pixel's window lies inside them).
  HugeVector<float> scratch_z, scratch_x, scratch_y;
};

/// The local normal's window (incidenceAngle).
struct NormalWindow {
  int radius_px = 3;                 ///< +-radius pixels along each image axis
  double max_depth_jump_rel = 0.05;  ///< neighbours with |z' - z| > this * z are ignored
};

/// What prepareFrame needs of FusionParams (the fields of the same names).
struct FramePrepParams {
  double min_depth_m = 0.05, max_depth_m = 3.0;  ///< depths outside become 0 (invalid)
  /// nullptr: no sigma^2 image (the variants without a sensor model). Not owned.
  const sensor::NoiseModel* noise = nullptr;
  double truncation_m = 0.0015;  ///< xi: sigma is normalized by it
  double max_incidence_rad =
      85.0 * 3.14159265358979323846 / 180.0;  ///< pixels seen more obliquely are rejected (85 deg)
  NormalWindow normal;
  /// Without a noise model too: the pixels without a normal or beyond max_incidence get
  /// depth 0, so that a count-weighted variant sees the input of the sensor-model ones
  /// (PixelMask::Common). With a noise model the cuts are the same either way.
  bool common_mask = false;
};

/// The FramePrepParams of `p`, with `noise` (nullptr for variants without sigma).
FramePrepParams framePrepParams(const FusionParams& p, const sensor::NoiseModel* noise);

struct Pixel {
  int u = 0, v = 0;
};

/// Incidence angle [rad] of pixel px of a depth image of k's size from the back-projected
/// points within the window's radius along each image axis (least-squares tangents;
/// neighbours beyond the depth jump are ignored). Negative when no normal can be estimated.
double incidenceAngle(const float* depth, const Intrinsics& k, Pixel px, const NormalWindow& window);

/// Depth range cut (and, with a noise model or common_mask, the normal and incidence cuts),
/// counting each pixel under its first reason in `counts` (pixel_mask.hpp).
/// Throws DataError (naming frame.source) when the depth image does not match k.
PreparedFrame prepareFrame(const DepthFrame& frame, const Intrinsics& k, const FramePrepParams& p);
/// The same into `out`, reusing its buffers (a fresh 5 MB per 640x480 frame costs page
/// faults that were a third of the preparation time here).
void prepareFrame(const DepthFrame& frame, const Intrinsics& k, const FramePrepParams& p, PreparedFrame& out);

}  // namespace probgrasp::fusion::detail
