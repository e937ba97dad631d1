#pragma once
// Next best view (thesis 4.3, eq 61-72, Alg 3-4): the one call the closed-loop simulation
// makes per policy step. Construct a ViewPlanner once per target (candidates, ray
// directions and their box intersections are fixed: thesis 4.3.1 "only evaluated once
// during the initialization"), then call plan() with the current volume, camera pose and
// robot state:
//
//   explore::ViewPlanner planner(explore::GridGeometry::of(vol), bbox, sensor_intrinsics, params);
//   explore::NbvResult r = planner.plan(vol, fusion_params, T_W_C, explore::GainKind::AverageEntropy, &robot_state);
//   if (r.chosen >= 0) { const auto& c = r.candidates[r.chosen]; c.view.T_W_C; c.q; }
//
// Candidates are evaluated in parallel (one task each, core/parallel.hpp); every number in
// the result is the same for any thread count (IK: see RobotState::ik).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/explore/candidates.hpp"
#include "probgrasp/explore/gain.hpp"
#include "probgrasp/explore/visibility.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::explore {

struct PlannerParams {
  CandidateParams candidates;  ///< eq 61-63
  /// The box voxels are counted in is the target bbox grown by this on every side [m];
  /// < 0: the volume's truncation distance xi, so that the positive band around the object
  /// (Fig 35, r1: "only mark the voxels within the positive truncation band") is inside.
  double bbox_padding_m = -1;
  double resolution_factor = 0.1;  ///< ray image = sensor image scaled by this (thesis, Breyer et al.: 1/10) [1]
  double gamma = 0.05;             ///< eq 69 cost weight [1], in [0, 1]
  double prior_variance = 1.0;     ///< sigma0^2 of the entropies' prior (gain.hpp) [normalized t^2]: sigma0 = xi
  double step_voxels = 1.0;        ///< Alg 4 march step [voxels]
  /// true: IK for every candidate (the JSON reports all); false: IK in descending utility
  /// order until the first reachable one (the rest stay reach_checked = false).
  bool check_all_reachability = true;
  nlohmann::json toJson() const;
};

/// The sensor whose reduced image the candidates cast (configs/explore: D435 at 640x480).
Intrinsics defaultSensorIntrinsics();

/// Reads the configs/explore/*.yaml keys (converted to JSON): theta_deg [list], phi_count,
/// phi_offset_deg, min_range_m, range_margin_m, radius_m, resolution_factor, gamma,
/// prior_variance_normalized, bbox_padding_m, step_voxels, check_all_reachability, and
/// sensor: {width_px, height_px, fx_px, fy_px, cx_px, cy_px}. Unknown keys and bad values
/// are a DataError naming `source` and the key.
void applyExploreConfig(PlannerParams& p, Intrinsics& sensor, const nlohmann::json& j, const std::string& source);

/// The arm carrying an eye-in-hand camera. Without a model every candidate is reachable.
struct RobotState {
  const robot::RobotModel* model = nullptr;
  Eigen::VectorXd q;                        ///< current joints: the IK seed [rad] (empty: model->ready)
  Transform T_W_B = Transform::Identity();  ///< robot base in world
  /// Flange -> camera (the hand-eye result, `probgrasp handeye --out`); nullopt: the
  /// model's named frame "camera" (configs/robots).
  std::optional<Transform> T_E_C;
  /// The validity of a solution (joint-limit margin, manipulability, self-collision, table).
  robot::CollisionMapParams validity;
  /// IK settings (frame_id is ignored: the flange target is solved). Candidate i uses seed
  /// ik.seed + i. The default budget counts CPU time so that load does not change results.
  robot::IkParams ik = defaultIkParams();
  static robot::IkParams defaultIkParams();
};

struct CandidateResult {
  ViewCandidate view;
  int64_t rays = 0;            ///< rays of the reduced image that meet the target box
  int64_t visible_voxels = 0;  ///< |V_vis| (eq 66)
  double gain = 0;             ///< the chosen GainKind's value
  double cost_rad = 0;         ///< eq 71 g(c, p_cam)
  double utility = 0;          ///< eq 69
  bool reach_checked = false;  ///< IK was attempted (always true with check_all_reachability)
  bool reachable = false;      ///< a valid, collision-free IK solution exists (true without a robot)
  Eigen::VectorXd q;           ///< that solution [rad] (empty without a robot)
  std::string reach_note;      ///< why not reachable ("no IK solution", "invalid: ...")
};

struct NbvResult {
  GainKind gain = GainKind::AverageEntropy;
  fusion::Variant variant = fusion::Variant::Proposed;  ///< of the volume (what H means: gainMeaning)
  std::vector<CandidateResult> candidates;              ///< in candidate order
  std::vector<int> ranking;  ///< candidate indices by utility, descending (ties: lower index)
  int chosen = -1;           ///< c* (eq 70): best-ranked reachable candidate, -1 when none
  double visibility_seconds = 0, reachability_seconds = 0;
  const CandidateResult* chosenCandidate() const {
    return chosen >= 0 ? &candidates[static_cast<size_t>(chosen)] : nullptr;
  }
};

class ViewPlanner {
 public:
  /// Prepares candidates and rays for one target. Throws UsageError naming the field when
  /// the bbox does not overlap the grid ("bbox"), reaches outside the grid by more than a
  /// voxel (the workspace: "bbox"), or a parameter is out of range. Candidates are placed
  /// around the bbox as given; voxels are counted in the padded box (bbox_padding_m).
  ViewPlanner(const GridGeometry& grid, const Eigen::AlignedBox3d& bbox, const Intrinsics& sensor,
              const PlannerParams& params = {});

  /// One policy step. `vol` must have the construction grid (UsageError "volume" otherwise);
  /// `T_W_C` is the current camera pose (UsageError "camera_pose" when not rigid).
  NbvResult plan(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Transform& T_W_C, GainKind gain,
                 const RobotState* robot = nullptr) const;

  const std::vector<ViewCandidate>& candidates() const { return candidates_; }
  const Eigen::AlignedBox3d& bbox() const { return bbox_; }
  const Eigen::AlignedBox3d& countingBox() const { return counting_box_; }  ///< bbox + padding
  const GridGeometry& grid() const { return grid_; }
  const BoxRegion& region() const { return region_; }
  const Intrinsics& rayImage() const { return ray_image_; }  ///< the reduced-resolution camera
  const PlannerParams& params() const { return params_; }
  /// Prepared rays of candidate i (those meeting the target box).
  const std::vector<PreparedRay>& rays(size_t i) const { return rays_[i]; }

 private:
  GridGeometry grid_;
  Eigen::AlignedBox3d bbox_, counting_box_;
  BoxRegion region_;
  BoxRegion hull_;  ///< the voxels any prepared ray crosses
  Intrinsics ray_image_;
  PlannerParams params_;
  std::vector<ViewCandidate> candidates_;
  std::vector<std::vector<PreparedRay>> rays_;
};

/// Planner construction and one plan() in one call (the `probgrasp nbv` path).
NbvResult nextBestView(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Eigen::AlignedBox3d& bbox,
                       const Transform& T_W_C, GainKind gain, const Intrinsics& sensor, const PlannerParams& params,
                       const RobotState* robot = nullptr);

/// The reduced-resolution camera: size round(w * f), focal lengths times f, principal
/// point (c + 1/2) f - 1/2 (pixel centres at integer coordinates, core/intrinsics.hpp).
Intrinsics reducedIntrinsics(const Intrinsics& k, double factor);

/// Eq 64: unit ray direction in the camera frame through pixel (u, v).
Eigen::Vector3d pixelRay(const Intrinsics& k, double u, double v);

/// JSON of a result: gain, gain_meaning (for `variant`), candidates
/// (index, theta_deg, phi_deg, radius_m, pose 4x4, position_m, rays, visible_voxels, gain,
/// cost_rad, utility, reach_checked, reachable, q_rad, reach_note), ranking, chosen.
nlohmann::json toJson(const NbvResult& r, fusion::Variant variant);

}  // namespace probgrasp::explore
