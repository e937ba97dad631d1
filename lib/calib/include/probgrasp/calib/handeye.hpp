#pragma once
// Hand-eye calibration (thesis 2.2.4: Tsai-Lenz): per-image PnP, cv::calibrateHandEye for
// the closed-form start, then a joint Ceres refinement of the hand-eye transform X, the
// target transform Y and a small correction of every robot pose (the robot's pose
// repeatability as its prior; optionally the intrinsics) on reprojection error. The
// refinement is kept only when it predicts held-out views better than the closed form
// (leave-one-view-out check, issue 18).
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
/// Which solution becomes HandEyeResult::X: the best leave-one-view-out prediction (auto),
/// or always the closed form / the refinement.
enum class HandEyeChoice { Auto, ClosedForm, Refined };

HandEyeMethod parseHandEyeMethod(const std::string& name);  ///< tsai|park|horaud|andreff|daniilidis
std::string toString(HandEyeMethod m);
HandEyeMode parseHandEyeMode(const std::string& name);  ///< eye-in-hand|eye-to-hand
std::string toString(HandEyeMode m);
HandEyeChoice parseHandEyeChoice(const std::string& name);  ///< auto|closed-form|refined
std::string toString(HandEyeChoice c);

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
  /// Robot pose uncertainty (1 sigma of the flange pose T_B_E per view, at the flange):
  /// the refinement estimates a correction of each robot pose with these priors, so that
  /// robot error is not absorbed into X, Y or K. Defaults: the Panda's published
  /// repeatability 0.1 mm (configs/robots/*.yaml pose_repeatability_m); the rotation is not
  /// published, 0.1 mm over a 0.2 m wrist lever = 5e-4 rad (0.029 deg). 0 = exact poses.
  double robot_position_sigma_m = 1.0e-4;
  double robot_rotation_sigma_rad = 5.0e-4;
  /// Image point noise (1 sigma per coordinate) [px]; 0 = estimated from the per-view PnP
  /// residuals (pooled RMS / sqrt 2, at least 0.05 px).
  double pixel_sigma_px = 0;
  /// Huber loss on the reprojection residual, in units of pixel_sigma_px (0 = plain least squares).
  double huber_sigmas = 3.0;
  /// Intrinsics are refined only from at least this many views ...
  size_t min_views_for_intrinsics = 12;
  /// ... when the refined fx and fy are determined to this relative 1-sigma (Ceres
  /// covariance of the refined problem) ...
  double max_intrinsics_rel_sigma = 0.01;
  /// ... and when they improve the leave-one-view-out check (like every refinement).
  HandEyeChoice choice = HandEyeChoice::Auto;
  /// Auto choice: a refinement replaces the closed form only when its leave-one-view-out
  /// RMS is lower by at least this fraction AND the per-view improvements are significant
  /// (mean > 2 standard errors). With robot error dominating, the two are statistically
  /// equal (1 % apart) and the closed form is kept.
  double min_lovo_improvement = 0.05;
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

/// The quality of one solution measured without ground truth.
struct HandEyeCheck {
  /// Leave-one-view-out: each view's target pose predicted by the solution fitted to the
  /// other views, X^-1 M_j Y; reprojection RMS of view j's points under that prediction
  /// [px] (mean and median over the views), and the prediction's difference to view j's
  /// own PnP pose (mean rotation [deg] and translation [m]). Empty (n_views 0) with < 4 views.
  size_t n_views = 0;
  double lovo_rms_px = 0, lovo_median_rms_px = 0;
  double lovo_rotation_deg = 0, lovo_translation_m = 0;
  std::vector<double> lovo_view_rms_px;
  /// Spread of the target pose Y_i = M_i^-1 X T_C_T_i (PnP of view i) over the views: RMS
  /// rotation angle [deg] and translation [m] about their chordal mean.
  double spread_rotation_deg = 0, spread_translation_m = 0;
};

/// One candidate solution (closed form, refined, refined with intrinsics).
struct HandEyeCandidate {
  std::string name;  ///< closed_form | refined | refined_intrinsics
  Transform X = Transform::Identity(), Y = Transform::Identity();
  Intrinsics intrinsics;
  double rms_px = 0;  ///< all points, all views, through the chain
  /// Robot pose corrections the refinement estimated: RMS over the views [m] / [rad].
  double robot_correction_rms_m = 0, robot_correction_rms_rad = 0;
  double intrinsics_rel_sigma = 0;  ///< max(sigma_fx / fx, sigma_fy / fy) (refined_intrinsics)
  int ceres_iterations = 0;
  HandEyeCheck check;
  /// Mean per-view leave-one-view-out improvement over the closed form and its standard error [px].
  double lovo_gain_px = 0, lovo_gain_se_px = 0;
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
  /// Every solution computed, side by side, and the one X / Y / intrinsics come from.
  std::vector<HandEyeCandidate> candidates;
  std::string chosen;
  std::string choice_reason;
  /// Why refine_intrinsics was not applied (empty when it was or was not asked for).
  std::string intrinsics_refused;
  double pixel_sigma_px = 0;  ///< the image noise used (given or estimated) [px]
};

/// Solves PnP for target pose T_C_T (no distortion; points already undistorted).
/// Throws DataError naming `source` when it fails.
Transform solveTargetPose(const std::vector<Eigen::Vector2d>& image_points,
                          const std::vector<Eigen::Vector3d>& object_points, const Intrinsics& k,
                          const std::string& source);

/// The calibration. Throws DataError when there are too few views (field "views") or the
/// robot motion is degenerate (field "T_B_E": rotationAxisSpread below
/// params.min_rotation_axis_spread, e.g. all robot rotations about one axis).
/// With refine, the candidates closed_form, refined (and refined_intrinsics when asked and
/// allowed) are all checked; params.choice picks X (auto: lowest lovo_rms_px; a refinement
/// must beat the closed form to be chosen).
HandEyeResult calibrateHandEye(const std::vector<HandEyeObservation>& views, const Intrinsics& k,
                               const HandEyeParams& params);

/// Residual JSON: rms_px, per-image errors, target-pose consistency, X and Y.
nlohmann::json toJson(const HandEyeResult& r);

/// The YAML transform file: frames, x y z qx qy qz qw, and the 4x4 matrix (row-major).
std::string handEyeYaml(const HandEyeResult& r);

}  // namespace probgrasp::calib
