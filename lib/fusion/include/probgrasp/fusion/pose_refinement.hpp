#pragma once
// Frame-to-model ICP refinement of the reported camera poses (thesis 2.2.4, eq 16-17).
//
// Each incoming frame is aligned with a ray cast of the current volume from the frame's
// (running-corrected) pose: projective pixel-to-pixel association, rejection of pairs whose
// distance or normal angle exceed a threshold, and the small-angle linearisation of eq 17
// solved through the normal equations A^T A x = A^T b (PCL's
// TransformationEstimationPointToPlaneLLS, which builds exactly that 6x6 system).
// The first frame defines the model; the correction found for a frame is kept and applied
// to the next frame's reported pose before its ICP ("reference subsequent frames to this
// accurate pose"), so a drift that grows along the trajectory is followed.
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::fusion {

enum class PoseRefinement { None, Icp };
/// "none" | "icp"; UsageError otherwise (naming `field`).
PoseRefinement parsePoseRefinement(const std::string& name, const std::string& field = "--refine-poses");
std::string poseRefinementName(PoseRefinement r);

struct IcpParams {
  int iterations = 2;            ///< linearised steps per frame, 1-3 (thesis: one usually suffices) [1]
  double max_distance_m = 0.01;  ///< pairs with ||p_s - p_g|| above this are rejected [m]
  double max_normal_angle_rad = 30.0 * 3.14159265358979323846 / 180.0;  ///< pairs with angle(n_s, n_g) above [rad]
  int min_inliers = 300;     ///< fewer accepted pairs: the pose is left unchanged [1]
  int pixel_stride = 2;      ///< every n-th pixel per image axis of the incoming frame [px]
  int normal_radius_px = 2;  ///< incoming-frame normals from neighbours +-this many pixels [px]
  /// A single step larger than this is not trusted (outlier-dominated solve) [m] / [rad].
  double max_step_m = 0.02;
  double max_step_rad = 5.0 * 3.14159265358979323846 / 180.0;
  void validate(const std::string& source) const;
};

/// One alignment of a depth image with the model.
struct IcpResult {
  Transform T_W_C = Transform::Identity();  ///< refined pose (== the initial pose when !applied)
  bool applied = false;
  std::string status;        ///< "ok" or why the pose was left unchanged
  size_t model_pixels = 0;   ///< ray-cast pixels with a surface
  size_t inliers = 0;        ///< accepted pairs in the last iteration
  double rms_initial_m = 0;  ///< point-to-plane RMS of the accepted pairs before the first step [m]
  double rms_m = 0;          ///< ... after the last step, re-associated [m]
  int iterations = 0;        ///< steps taken
};

/// Aligns `depth` (metres, camera frame) with a ray cast of `model` from T_W_C_init.
/// Depths outside [min_depth_m, max_depth_m] are ignored.
IcpResult alignToModel(const TsdfVolume& model, const DepthImage& depth, const Intrinsics& k,
                       const Transform& T_W_C_init, const IcpParams& p, double min_depth_m, double max_depth_m);

/// One linearised point-to-plane step (eq 16-17): the rigid X minimising
/// sum ((X src_i - dst_i) . n_i)^2 with small angles, via PCL's normal-equation solve.
Transform pointToPlaneStep(const std::vector<Eigen::Vector3f>& src, const std::vector<Eigen::Vector3f>& dst,
                           const std::vector<Eigen::Vector3f>& dst_normals);

/// The correction applied to one frame: reported pose -> pose used for integration.
/// translation_m is the camera-centre displacement, rotation_rad the angle of R_used R_rep^T.
struct FrameCorrection {
  int frame = 0;
  bool refined = false;  ///< ICP succeeded on this frame (else the running correction alone)
  std::string status;
  double translation_m = 0;
  double rotation_rad = 0;
  size_t model_pixels = 0, inliers = 0;
  double rms_initial_m = 0, rms_m = 0;
  int iterations = 0;
  Transform T_W_C_reported = Transform::Identity();
  Transform T_W_C_used = Transform::Identity();
  nlohmann::json toJson() const;
};

/// The running correction of a sequence. The correction is world-side about the camera
/// centre: R_used = dR R_reported, c_used = c_reported + dc (the form of an arm's pose error
/// at the flange); it is updated from each successful ICP and carried to the next frame.
class PoseRefiner {
 public:
  PoseRefiner(IcpParams p, double min_depth_m, double max_depth_m);
  /// The pose to integrate `frame` with. The first call returns the reported pose (the first
  /// frame defines the model); later calls run ICP against `model` from the running-corrected
  /// pose. Records a FrameCorrection either way.
  Transform refine(const TsdfVolume& model, const DepthFrame& frame, const Intrinsics& k);
  const std::vector<FrameCorrection>& corrections() const { return corrections_; }

 private:
  IcpParams p_;
  double min_depth_m_, max_depth_m_;
  Eigen::Matrix3d dR_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dc_ = Eigen::Vector3d::Zero();
  std::vector<FrameCorrection> corrections_;
};

}  // namespace probgrasp::fusion
