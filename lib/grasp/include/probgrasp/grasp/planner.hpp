#pragma once
// The grasp planner: contacts -> pairs -> pose resolution -> reachability, for one of three
// evaluators (`--evaluator`): probabilistic (thesis 5.1-5.3), antipodal-energy (2.1.6),
// cluster (2.2.6). Ranking: probabilistic by P_fc, then eq 109 sum; antipodal-energy by
// 1/E_g; cluster by eq 20 quality. Ties broken by contact indices (deterministic).
//
// Pose resolution is the expensive step, so pairs are resolved in rank order until
// `max_grasps` collision-free (and, with a robot, reachable) grasps are found or
// `max_pairs_resolved` pairs were tried. The order before resolution: P_fc; 1/E_g; for
// cluster the eq 19 pair score (eq 20 needs the resolved pose and ranks the result). Pairs
// of equal key keep their (a, b) order, so on clean data, where many pairs reach P_fc ~ 1,
// the eq 109 sum ranks only among the resolved ones.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/grasp/baselines.hpp"
#include "probgrasp/grasp/contacts.hpp"
#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/grasp/pairs.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"
#include "probgrasp/grasp/support_plane.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::grasp {

enum class Evaluator { Probabilistic, AntipodalEnergy, Cluster };
Evaluator parseEvaluator(const std::string& s);  ///< "probabilistic" | "antipodal-energy" | "cluster"
std::string evaluatorName(Evaluator e);

/// The checks beyond eq 108 at the grasp pose (issue 14 "the environment in the check"),
/// each switchable. The fused volume is read by the eq 18 rule of PoseParams.
struct ExecutionParams {
  /// Support plane in world (the table top, support_plane.hpp; none: no plane check). Every
  /// point of the hand at the pre-grasp opening, of the wrist boxes and of the arm's
  /// capsules must lie at least `plane_clearance_m` above it (on the normal's side).
  std::optional<SupportPlane> support_plane;
  double plane_clearance_m = 0.0;
  bool check_support_plane = true;
  /// The approach from the pre-grasp pose (the TCP `approach_distance_m` back along its z)
  /// to the grasp, fingers at the maximum opening: the hand's boxes swept along the approach
  /// (each box extended backwards by the distance, conservative) must read free by eq 108
  /// where the space was observed. Never observed space (outside the volume, unallocated,
  /// W = 0) blocks the sweep only with approach_unknown_blocks: on fused sensor-rate scenes
  /// the space 0.1 m behind a steep approach is mostly unobserved and the strict reading
  /// removed most grasps (bench/grasp/RESULTS.md); the final pose keeps eq 108's rule.
  double approach_distance_m = 0.10;
  bool check_approach = true;
  bool approach_unknown_blocks = false;
  /// When eq 109's winner fails the support plane or the approach sweep: how many of the
  /// pair's other free poses (largest eq 109 sum first) to try. Each try evaluates the
  /// whole half circle once and sweeps the hand, about 5 ms per pair on the sensor-rate
  /// YCB scenes, so the default 0 removes the pair (bench/grasp/RESULTS.md).
  int alternative_poses = 0;
  /// The lift after closing: the hand with the fingers at the expected width (the pair's
  /// width), moved lift_distance_m along `up` (PoseParams::up, world +z), must stay above
  /// the support plane and contain no known occupied voxel centre (measured at or above the
  /// eq 108 gate, mu <= 0) outside the target box; the object inside the box moves with
  /// the hand, unknown space does not block (lib/grasp arm_environment.hpp).
  double lift_distance_m = 0.10;
  bool check_lift = true;
  /// The wrist boxes (GripperModel::wrist: the last link and the flange) at the pre-grasp
  /// pose, along the approach and along the lift must clear the support plane and the
  /// known occupied voxels (outside the target box during the lift); unknown space does not
  /// block them (as for the arm). On by default (`--no-wrist-check` switches it off).
  bool check_wrist = true;
  /// With a robot: the arm's capsules (links 2 .. n-1) at the IK solution must clear the
  /// support plane and the fused occupied voxels (beyond the thesis; lib/grasp
  /// arm_environment.hpp). Unknown space does not block the arm.
  bool check_arm = true;
  /// Diversity (non-maximum suppression in pose space): a grasp is dropped when a better one
  /// has its TCP within nms_distance_m and its rotation within nms_angle_rad (the fingers'
  /// swap, a turn by pi about z, is the same grasp). 0 for either disables.
  double nms_distance_m = 0.01;
  double nms_angle_rad = 0.2617993877991494;  ///< 15 deg
  /// Finger depths along the approach [m]: each pair is resolved with the TCP moved by d
  /// along its approach axis (d < 0: the fingers reach less deep, the palm stays farther
  /// out); the best free one wins (eq 109 sum, ties to the first listed). {0}: eq 109 alone.
  std::vector<double> standoffs_m = {0.0};
  /// Reference mode for the tests (no CLI flag): every check on every resolved candidate,
  /// and the approach sweep read point by point (no brick skipping).
  /// By default a candidate within the NMS thresholds of an accepted grasp that it cannot
  /// outrank is not checked further (it could only be suppressed); the grasps returned are
  /// the same (tests/grasp/test_planner_lazy.cpp), only stats.removed counts fewer.
  bool eager_checks = false;
};

struct GraspParams {
  Evaluator evaluator = Evaluator::Probabilistic;
  ContactParams contacts;
  PairParams pairs;
  PoseParams poses;
  EnergyParams energy;
  ClusterParams cluster;
  int max_grasps = 10;            ///< `--top K`
  int max_pairs_resolved = 2000;  ///< cap on pose resolutions per call
  ExecutionParams execution;
  nlohmann::json toJson() const;
};

/// Optional reachability: IK for the flange pose T_W_base^-1 T_W_tcp T_flange_tcp^-1 and the
/// validity of the solution (solutionAccepted). When that fails, the same grasp with the
/// fingers swapped (T_W_tcp turned by pi about its z) is tried; if it succeeds, the Grasp
/// holds the turned pose and swapped contacts.
struct Reachability {
  const robot::RobotModel* robot = nullptr;
  Eigen::Isometry3d T_W_base = Eigen::Isometry3d::Identity();
  robot::IkParams ik;
  robot::CollisionMapParams validity;  ///< margins for configurationInvalid
  /// Optional pre-filter (thesis 4.5.1: the map answers "near the invalid set", the exact
  /// check decides). With map_min_distance_rad > 0 a solution whose nearest surface cell is
  /// closer than that is rejected before the exact check (an extra margin: it can only
  /// reject more); with 0 (default) the map is not consulted. A map of surface cells cannot
  /// tell inside from outside by distance, so it never accepts on its own.
  const robot::CollisionMap* map = nullptr;
  double map_min_distance_rad = 0.0;
  Eigen::VectorXd seed;  ///< IK seed (empty: the robot's ready pose)
};

/// Which checks a grasp passed (JSON `checks`); std::nullopt = not run (switched off, or
/// nothing to check it against, e.g. no robot or no support plane).
struct GraspChecks {
  bool hand_free = false;               ///< eq 108 at the grasp pose
  std::optional<bool> support_plane;    ///< ExecutionParams::check_support_plane
  std::optional<bool> approach;         ///< ExecutionParams::check_approach
  std::optional<bool> lift;             ///< ExecutionParams::check_lift
  std::optional<bool> wrist;            ///< ExecutionParams::check_wrist
  std::optional<bool> ik;               ///< an IK solution of the flange pose
  std::optional<bool> joint_valid;      ///< solutionAccepted (limits, self-collision, ...)
  std::optional<bool> arm_environment;  ///< ExecutionParams::check_arm
  bool all() const {
    for (const std::optional<bool>& c : {support_plane, approach, lift, wrist, ik, joint_valid, arm_environment})
      if (c && !*c) return false;
    return hand_free;
  }
};

/// One grasp, in the world frame of the volume (toJson converts to the requested frame).
/// What a controller needs: the TCP and flange poses, the pre-grasp pose and approach
/// distance, the opening before closing and the expected width, the joint solution.
struct Grasp {
  Eigen::Isometry3d T_W_tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_W_flange = Eigen::Isometry3d::Identity();    ///< T_W_tcp T_flange_tcp^-1
  Eigen::Isometry3d T_W_pregrasp = Eigen::Isometry3d::Identity();  ///< TCP approach_distance_m back along z
  double approach_distance_m = 0;
  double opening_m = 0;   ///< finger opening before closing (pre-grasp)
  double width_m = 0;     ///< expected width after closing (the contacts' distance)
  double standoff_m = 0;  ///< the ExecutionParams::standoffs_m entry chosen
  Eigen::Vector3d contact[2], normal[2];
  std::optional<double> p_fc;  ///< eq 98; none for the deterministic evaluators
  Evaluator evaluator = Evaluator::Probabilistic;
  double score = 0;             ///< the evaluator's ranking score (P_fc, 1/E_g, eq 20)
  double clearance_m = 0;       ///< eq 108 minimum times the truncation
  double tsdf_sum = 0;          ///< eq 109
  bool collision_free = false;  ///< eq 108 and every execution check that ran
  bool ik_ok = false;           ///< false when no robot was given
  bool configuration_valid = false;
  bool feasible = false;  ///< checks.all()
  GraspChecks checks;
  Eigen::VectorXd q;  ///< IK solution when ik_ok
  std::uint32_t contact_index[2] = {0, 0};
};

struct GraspResult {
  std::vector<Grasp> grasps;  ///< ranked, feasible first, at most max_grasps
  ContactStats contacts;
  size_t pairs = 0;  ///< pairs passing the evaluator's test (P_fc > P_thr, eq 11)
  size_t pairs_resolved = 0;
  size_t collision_free = 0;  ///< pairs with a free pose by eq 108
  size_t reachable = 0;       ///< meaningful only when reachability_checked
  bool reachability_checked = false;
  /// Candidates dropped by the non-maximum suppression: feasible grasps next to a better one,
  /// and candidates next to a better accepted grasp that were not checked further.
  size_t suppressed = 0;
  /// Candidates removed per reason ("eq108", "support_plane", "approach", "lift", "wrist", "ik",
  /// "joint_valid", "arm_environment"), and the first reason that removed the best-ranked candidate (empty
  /// when it passed or when no pair was resolved).
  std::map<std::string, size_t> removed;
  std::string first_removal;
  /// Probabilistic evaluator: the largest P_fc over every contact pair within the opening
  /// (before pose resolution), whether or not it passed P_thr (> P_thr exactly when
  /// `pairs` > 0); 0 when no pair has P_fc > 0. Deterministic evaluators: 1 when some
  /// pair passed eq 11, else 0.
  double best_p_fc = 0;
  Evaluator evaluator = Evaluator::Probabilistic;
  double p_threshold = 0;
  /// The eq 108 low-weight gate as applied (PoseParams::min_weight after resolving the
  /// default -1 to the extraction's weight threshold; 0 = the literal eq 108).
  double pose_min_weight = 0;
  /// Why no grasp is reported (empty when some is): a sentence for stderr and the JSON.
  std::string emptyReason() const;
};

/// Plans grasps on the volume (fp = the fusion parameters it was fused with) for the
/// object inside `box`. `timer` receives stages "contacts", "pairs", "samples" (gripper
/// points, cached per thread), "ranking" (the incremental sort), "poses" and "ik".
GraspResult planGrasps(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Eigen::AlignedBox3d& box,
                       const GripperModel& gripper, const stats::FcLut& lut, const GraspParams& p,
                       const Reachability* reach = nullptr, StageTimer* timer = nullptr);

/// The validity decision for an IK solution (every joint): the map margin when configured
/// (see Reachability::map), then always the exact check of the full joint vector
/// (robot::solutionInvalid: every joint's limit with the margin, self-collision at the real
/// q7, manipulability, table plane).
bool solutionAccepted(const Reachability& reach, const Eigen::VectorXd& q);

/// A grasp's JSON (tools/probgrasp/GRASP-JSON.md); poses in frame F given T_F_W, named
/// `frame` ("world", "base", "camera").
nlohmann::json toJson(const Grasp& g, const Eigen::Isometry3d& T_F_W = Eigen::Isometry3d::Identity(),
                      const std::string& frame = "world");
/// The `grasp` JSON result body (grasps, stats); the CLI adds version, parameters, seed.
nlohmann::json toJson(const GraspResult& r, const Eigen::Isometry3d& T_F_W = Eigen::Isometry3d::Identity(),
                      const std::string& frame = "world");

/// The force-closure table for grasping: loads `path` when given, otherwise the cached
/// default table ($PROBGRASP_CACHE_DIR/fc_lut/<params hash>.bin), building it once.
stats::FcLut loadOrBuildFcLut(const std::string& path, const stats::FcLutParams& params = {});

}  // namespace probgrasp::grasp
