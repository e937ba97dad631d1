#pragma once
// Hand-eye calibration (thesis 2.2.4: Tsai-Lenz): per-image PnP, cv::calibrateHandEye for
// the closed-form start, then a joint Ceres refinement of the hand-eye transform X and
// the target transform Y (optionally the intrinsics) on reprojection error.
//   eye-in-hand: X = T_E_C (camera in flange), Y = T_B_T (target in base),
//                T_C_T_i = X^-1 * T_B_E_i^-1 * Y
//   eye-to-hand: X = T_B_C (camera in base),   Y = T_E_T (target in flange),
//                T_C_T_i = X^-1 * T_B_E_i * Y
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"

namespace probgrasp::calib {

enum class HandEyeMethod { Tsai, Park, Horaud, Andreff, Daniilidis };
enum class HandEyeMode { EyeInHand, EyeToHand };

HandEyeMethod parseHandEyeMethod(const std::string& name);  ///< tsai|park|horaud|andreff|daniilidis
std::string toString(HandEyeMethod m);
HandEyeMode parseHandEyeMode(const std::string& name);  ///< eye-in-hand|eye-to-hand
std::string toString(HandEyeMode m);

struct HandEyeParams {
  HandEyeMethod method = HandEyeMethod::Tsai;
  HandEyeMode mode = HandEyeMode::EyeInHand;
  bool refine = true;              ///< joint Ceres refinement after the closed form
  bool refine_intrinsics = false;  ///< also refine fx, fy, cx, cy
  int max_iterations = 200;        ///< Ceres iterations
  size_t min_images = 3;           ///< fewer usable views is a DataError
  /// Degenerate motion: sqrt(lambda2 / lambda1) of the scatter sum r r^T of the relative
  /// robot rotations' rotation vectors r (all view pairs) below this is a DataError. 0 when
  /// every rotation shares one axis (the rotation of X about it and the translation along
  /// it are then unobservable, Tsai-Lenz 1989). Why 0.02: the axes then spread by less than
  /// atan(0.02) = 1.1 deg, and the error of X about the common axis grows like the
  /// measurement error / 0.02 (a 0.05 deg PnP rotation error gives > 2.5 deg).
  double min_rotation_axis_spread = 0.02;
};

/// sqrt(lambda2 / lambda1) of sum r_ij r_ij^T over all view pairs i < j, r_ij the rotation
/// vector (angle * axis) of M_i M_j^-1 (M_i = T_B_E_i^-1 eye-in-hand, T_B_E_i eye-to-hand):
/// 0 when all relative rotations share one axis, 1 for an isotropic spread of two axes
/// or more. 0 for fewer than two views or no rotation at all.
double rotationAxisSpread(const std::vector<Transform>& T_B_E, HandEyeMode mode);

/// One view: the robot pose and the target points seen in the (undistorted) image.
struct HandEyeObservation {
  std::string source;                          ///< image file, for messages and residuals
  Transform T_B_E;                             ///< flange in base (robot forward kinematics)
  std::vector<Eigen::Vector2d> image_points;   ///< [px], distortion already removed
  std::vector<Eigen::Vector3d> object_points;  ///< [m] in the target frame
};

struct HandEyeImageResidual {
  std::string source;
  size_t n_points = 0;
  double rms_px = 0;           ///< with the calibrated chain X^-1 M_i Y
  double pnp_rms_px = 0;       ///< with this image's own PnP pose
  double position_diff_m = 0;  ///< |t(PnP) - t(chain)| of T_C_T
  double orientation_diff_deg = 0;
};

struct HandEyeResult {
  HandEyeParams params;
  Transform X = Transform::Identity();          ///< T_E_C (eye-in-hand) or T_B_C (eye-to-hand)
  Transform Y = Transform::Identity();          ///< T_B_T (eye-in-hand) or T_E_T (eye-to-hand)
  Transform X_initial = Transform::Identity();  ///< closed-form result before refinement
  Intrinsics intrinsics;                        ///< refined when refine_intrinsics
  double rms_px = 0;  ///< sqrt(mean |e|^2) over all points of all views (e = 2D reprojection error)
  /// sqrt(Ceres cost / number of scalar residuals) = sqrt(0.5 sum r^2 / 2N) = rms_px / 2: the
  /// number ROS-Industrial's industrial_calibration tests against ("< 1.5 px").
  double sqrt_cost_per_residual_px = 0;
  double initial_rms_px = 0;  ///< closed form + averaged Y
  double mean_position_diff_m = 0;
  double mean_orientation_diff_deg = 0;
  std::vector<HandEyeImageResidual> images;
  int ceres_iterations = 0;
};

/// Solves PnP for target pose T_C_T (no distortion; points already undistorted).
/// Throws DataError naming `source` when it fails.
Transform solveTargetPose(const std::vector<Eigen::Vector2d>& image_points,
                          const std::vector<Eigen::Vector3d>& object_points, const Intrinsics& k,
                          const std::string& source);

/// The calibration. Throws DataError when there are too few views (field "views") or the
/// robot motion is degenerate (field "T_B_E": rotationAxisSpread below
/// params.min_rotation_axis_spread, e.g. all robot rotations about one axis).
HandEyeResult calibrateHandEye(const std::vector<HandEyeObservation>& views, const Intrinsics& k,
                               const HandEyeParams& params);

/// Residual JSON: rms_px, per-image errors, target-pose consistency, X and Y.
nlohmann::json toJson(const HandEyeResult& r);

/// The YAML transform file: frames, x y z qx qy qz qw, and the 4x4 matrix (row-major).
std::string handEyeYaml(const HandEyeResult& r);

}  // namespace probgrasp::calib
