#pragma once
// The terms of projective point-to-plane ICP (thesis eq 16-17) shared by the pose
// refinement (pose_refinement_icp.cpp) and the frame-to-model tracker (tracking_icp.cpp):
// incoming samples with normals, projective association with the distance / angle tests,
// and the conditioning guard of the normal equations.
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/core/image.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/fusion/pose_refinement.hpp"
#include "probgrasp/fusion/raycast.hpp"

namespace probgrasp::fusion::detail {

/// Smallest / largest eigenvalue of the (lever-arm scaled) A^T A below which the geometry is
/// taken not to fix all six degrees of freedom. A single plane gives exactly 0 for three of
/// them; ray-cast normals of a fused plane (1 mm voxels) measured 6e-5, a floor with a dozen
/// part-sized spheres 1.3e-3 to 1.9e-3 (tests/fusion/test_pose_refinement.cpp).
constexpr double kMinConditioning = 2e-4;

struct IcpSample {
  Eigen::Vector3f p, n;  // incoming point and normal, camera frame of the frame
};

/// Incoming points (every p.pixel_stride-th pixel) with a normal from the +-p.normal_radius_px
/// neighbours (central differences, cross product), oriented towards the camera; neighbours
/// across a depth jump (> 5 % of z) drop the pixel.
std::vector<IcpSample> incomingSamples(const DepthImage& depth, const Intrinsics& k, const IcpParams& p, double zmin,
                                       double zmax);

struct IcpPairs {
  std::vector<Eigen::Vector3f> src, dst, normals;
  double rms_m = 0;  ///< point-to-plane RMS of the accepted pairs [m]
};

/// Projective association of X p with the ray-cast image (same intrinsics k), then the
/// distance (p.max_distance_m) and normal-angle (p.max_normal_angle_rad) tests.
IcpPairs associate(const std::vector<IcpSample>& samples, const Eigen::Isometry3f& X, const RaycastResult& model,
                   const Intrinsics& k, const IcpParams& p);

/// Ratio of the extreme eigenvalues of the eq 17 normal matrix A^T A (rows [p x n, n]),
/// with the rotation columns divided by the RMS lever arm so that both halves are unitless.
double conditioning(const IcpPairs& pr);

}  // namespace probgrasp::fusion::detail
