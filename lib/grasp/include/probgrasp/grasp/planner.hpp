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
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::grasp {

enum class Evaluator { Probabilistic, AntipodalEnergy, Cluster };
Evaluator parseEvaluator(const std::string& s);  ///< "probabilistic" | "antipodal-energy" | "cluster"
std::string evaluatorName(Evaluator e);

struct GraspParams {
  Evaluator evaluator = Evaluator::Probabilistic;
  ContactParams contacts;
  PairParams pairs;
  PoseParams poses;
  EnergyParams energy;
  ClusterParams cluster;
  int max_grasps = 10;              ///< `--top K`
  int max_pairs_resolved = 2000;    ///< cap on pose resolutions per call
  nlohmann::json toJson() const;
};

/// Optional reachability: IK for the flange pose T_W_base^-1 T_W_tcp T_flange_tcp^-1 and the
/// validity of the solution (robot::configurationInvalid, or the collision map's nearest
/// surface cell farther than `map_min_distance_rad` when a map is given). When that fails,
/// the same grasp with the fingers swapped (T_W_tcp turned by pi about its z) is tried; if
/// it succeeds, the Grasp holds the turned pose and swapped contacts.
struct Reachability {
  const robot::RobotModel* robot = nullptr;
  Eigen::Isometry3d T_W_base = Eigen::Isometry3d::Identity();
  robot::IkParams ik;
  robot::CollisionMapParams validity;           ///< margins for configurationInvalid
  const robot::CollisionMap* map = nullptr;     ///< optional
  double map_min_distance_rad = 0.0;
  Eigen::VectorXd seed;                         ///< IK seed (empty: the robot's ready pose)
};

struct Grasp {
  Eigen::Isometry3d T_W_tcp = Eigen::Isometry3d::Identity();
  double width_m = 0;
  Eigen::Vector3d contact[2], normal[2];
  double p_fc = 0;               ///< eq 98 (1 for deterministic evaluators)
  double score = 0;              ///< the evaluator's ranking score
  double clearance_m = 0;        ///< eq 108 minimum times the truncation
  double tsdf_sum = 0;           ///< eq 109
  bool collision_free = false;
  bool ik_ok = false;            ///< false when no robot was given
  bool configuration_valid = false;
  bool feasible = false;         ///< collision-free and (without a robot) true, (with) IK ok and valid
  Eigen::VectorXd q;             ///< IK solution when ik_ok
  std::uint32_t contact_index[2] = {0, 0};
};

struct GraspResult {
  std::vector<Grasp> grasps;     ///< ranked, feasible first, at most max_grasps
  ContactStats contacts;
  size_t pairs = 0;              ///< pairs passing the evaluator's test (P_fc > P_thr, eq 11)
  size_t pairs_resolved = 0;
  size_t collision_free = 0, reachable = 0;
  /// Probabilistic evaluator: the largest P_fc over every contact pair within the opening
  /// (before pose resolution), whether or not it passed P_thr (> P_thr exactly when
  /// `pairs` > 0); 0 when no pair has P_fc > 0. Deterministic evaluators: 1 when some
  /// pair passed eq 11, else 0.
  double best_p_fc = 0;
  /// The eq 108 low-weight gate as applied (PoseParams::min_weight after resolving the
  /// default -1 to the extraction's weight threshold; 0 = the literal eq 108).
  double pose_min_weight = 0;
};

/// Plans grasps on the volume (fp = the fusion parameters it was fused with) for the
/// object inside `box`. `timer` receives stages "contacts", "pairs", "samples" (gripper
/// points, cached per thread), "ranking" (the incremental sort), "poses" and "ik".
GraspResult planGrasps(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Eigen::AlignedBox3d& box,
                       const GripperModel& gripper, const stats::FcLut& lut, const GraspParams& p,
                       const Reachability* reach = nullptr, StageTimer* timer = nullptr);

nlohmann::json toJson(const Grasp& g);
/// The `grasp` JSON result body (grasps, stats); the CLI adds version, parameters, seed.
nlohmann::json toJson(const GraspResult& r);

/// The force-closure table for grasping: loads `path` when given, otherwise the cached
/// default table ($PROBGRASP_CACHE_DIR/fc_lut/<params hash>.bin), building it once.
stats::FcLut loadOrBuildFcLut(const std::string& path, const stats::FcLutParams& params = {});

}  // namespace probgrasp::grasp
