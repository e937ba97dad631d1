// PoseRefiner (the running correction of a sequence), parameter checks, JSON.
#include <cmath>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/pose_refinement.hpp"

namespace probgrasp::fusion {

PoseRefinement parsePoseRefinement(const std::string& name, const std::string& field) {
  if (name == "none") return PoseRefinement::None;
  if (name == "icp") return PoseRefinement::Icp;
  throwUsageError(field, "unknown pose refinement '" + name + "' (expected none or icp)");
}

std::string poseRefinementName(PoseRefinement r) { return r == PoseRefinement::Icp ? "icp" : "none"; }

void IcpParams::validate(const std::string& source) const {
  if (iterations < 1 || iterations > 3) throwDataError(source, "icp_iterations", "expected 1, 2 or 3");
  if (!(max_distance_m > 0)) throwDataError(source, "icp_max_distance_m", "must be > 0");
  if (!(max_normal_angle_rad > 0 && max_normal_angle_rad <= M_PI))
    throwDataError(source, "icp_max_normal_angle_deg", "must lie in (0, 180]");
  if (min_inliers < 6) throwDataError(source, "icp_min_inliers", "must be >= 6 (six unknowns)");
  if (pixel_stride < 1) throwDataError(source, "icp_pixel_stride", "must be >= 1");
  if (normal_radius_px < 1) throwDataError(source, "icp_normal_radius_px", "must be >= 1");
  if (!(max_step_m > 0)) throwDataError(source, "icp_max_step_m", "must be > 0");
  if (!(max_step_rad > 0)) throwDataError(source, "icp_max_step_deg", "must be > 0");
}

nlohmann::json FrameCorrection::toJson() const {
  return {{"frame", frame},
          {"refined", refined},
          {"status", status},
          {"translation_m", translation_m},
          {"rotation_rad", rotation_rad},
          {"model_pixels", model_pixels},
          {"inliers", inliers},
          {"rms_initial_m", rms_initial_m},
          {"rms_m", rms_m},
          {"iterations", iterations}};
}

PoseRefiner::PoseRefiner(IcpParams p, double min_depth_m, double max_depth_m)
    : p_(p), min_depth_m_(min_depth_m), max_depth_m_(max_depth_m) {
  p_.validate("pose refinement parameters");
}

Transform PoseRefiner::refine(const TsdfVolume& model, const DepthFrame& frame, const Intrinsics& k) {
  FrameCorrection c;
  c.frame = frame.index;
  c.T_W_C_reported = frame.T_W_C;
  const Eigen::Matrix3d R_rep = frame.T_W_C.linear();
  const Eigen::Vector3d c_rep = frame.T_W_C.translation();
  // The running correction (from the previous frames) gives the initial pose.
  Transform guess = Transform::Identity();
  guess.linear() = dR_ * R_rep;
  guess.translation() = c_rep + dc_;
  if (corrections_.empty()) {
    c.status = "first frame: defines the model";
    c.T_W_C_used = frame.T_W_C;
  } else {
    const IcpResult r = alignToModel(model, frame.depth, k, guess, p_, min_depth_m_, max_depth_m_);
    c.refined = r.applied;
    c.status = r.status;
    c.model_pixels = r.model_pixels;
    c.inliers = r.inliers;
    c.rms_initial_m = r.rms_initial_m;
    c.rms_m = r.rms_m;
    c.iterations = r.iterations;
    c.T_W_C_used = r.T_W_C;
    if (r.applied) {
      // Re-project onto SO(3): the composed rotations drift from orthonormality in float steps.
      const Eigen::Quaterniond q(r.T_W_C.linear());
      c.T_W_C_used.linear() = q.normalized().toRotationMatrix();
      dR_ = c.T_W_C_used.linear() * R_rep.transpose();
      dc_ = c.T_W_C_used.translation() - c_rep;
    } else {
      spdlog::warn("pose refinement, frame {}: {}; the running correction alone is applied", frame.index, r.status);
    }
  }
  c.translation_m = (c.T_W_C_used.translation() - c_rep).norm();
  c.rotation_rad = Eigen::AngleAxisd(c.T_W_C_used.linear() * R_rep.transpose()).angle();
  spdlog::debug("pose refinement, frame {}: {} ({:.3f} mm, {:.4f} deg, {} inliers, rms {:.3f} -> {:.3f} mm)",
                frame.index, c.status, c.translation_m * 1e3, c.rotation_rad * 180 / M_PI, c.inliers,
                c.rms_initial_m * 1e3, c.rms_m * 1e3);
  corrections_.push_back(c);
  return c.T_W_C_used;
}

}  // namespace probgrasp::fusion
