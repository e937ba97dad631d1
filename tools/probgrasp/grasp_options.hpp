#pragma once
// The grasp-planning options that `grasp` and `replay` share (same names and defaults) and
// their resolution into grasp::GraspParams, the gripper, and the optional robot
// reachability. Header-only like fuse_options.hpp (tools/CMakeLists.txt compiles cmd_*.cpp).
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "flag_alias.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/grasp/support_plane.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/collision_map_robot.hpp"

namespace probgrasp::cli {

struct GraspCliOptions {
  std::string evaluator = "probabilistic", gripper = "panda_hand", robot, robot_base, collision_map, fc_lut;
  int top = 10;
  double p_threshold = 0.85;
  int max_pairs = 2000;
  double angle_step_deg = 10.0;
  bool open_to_width = false;
  double opening_margin_m = 0.01;
  double ik_budget_s = 0.005;
  double map_min_distance_rad = 0.0;
  std::optional<double> max_width_m;
  std::optional<double> pose_min_weight;
  std::string low_weight_rule = "probability";
  double max_occupied_probability = 0.55;
  std::optional<double> support_plane_z_m;
  double plane_clearance_m = 0.0;
  bool no_plane_check = false;
  double approach_distance_m = 0.10;
  bool no_approach_check = false;
  bool no_arm_check = false;
  double lift_distance_m = 0.10;
  bool no_lift_check = false;
  bool no_wrist_check = false;
  int alternative_poses = 0;
  double nms_distance_m = 0.01;
  double nms_angle_deg = 15.0;
  std::string standoffs_m = "0";
};

/// `per` completes the help of the per-call limits ("" for grasp, " per step" for replay).
inline void addGraspOptions(CLI::App* sub, GraspCliOptions& o, const std::string& per = "") {
  sub->add_option("--evaluator", o.evaluator, "probabilistic | antipodal-energy | cluster")->capture_default_str();
  sub->add_option("--top", o.top, "Number of grasps reported" + per + ", K [1]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--p-threshold", o.p_threshold, "Force-closure probability threshold P_thr (eq 107) [1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--gripper", o.gripper, "configs/grippers/NAME.yaml or a path to a gripper YAML")
      ->capture_default_str();
  sub->add_option("--max-width", o.max_width_m, "Widest contact pair [m], > 0 (default: the gripper's maximum opening)")
      ->check(positiveNumber());
  sub->add_option("--max-pairs", o.max_pairs, "Pose resolutions tried at most" + per + " [1]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--angle-step", o.angle_step_deg, "Approach angle step on the half circle [deg]")
      ->check(CLI::Range(0.1, 180.0))
      ->capture_default_str();
  sub->add_flag("--open-to-width", o.open_to_width,
                "Pre-grasp opening = pair width + 2 * --opening-margin instead of the maximum opening");
  sub->add_option("--opening-margin", o.opening_margin_m, "Margin per finger with --open-to-width [m]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--pose-min-weight", o.pose_min_weight,
                  "Eq 108 check: measured voxels with 0 < W < this read as free (unreliable, not part of the "
                  "reconstruction); never observed voxels stay occupied. 0 = literal eq 108 (default: the "
                  "volume's extraction threshold in weight units)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--low-weight-rule", o.low_weight_rule,
                  "How eq 108 reads measured voxels below --pose-min-weight: free (always free, the old rule), "
                  "mean-sign (free only where mu > 0), probability (free where P(occupied) = Phi(-mu sqrt(W)) < "
                  "--max-occupied-probability)")
      ->check(CLI::IsMember({"free", "mean-sign", "probability"}))
      ->capture_default_str();
  sub->add_option("--max-occupied-probability", o.max_occupied_probability,
                  "With --low-weight-rule probability: a low-weight voxel reads free below this P(occupied) [1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--support-plane-z", o.support_plane_z_m,
                  "Support plane (table top) z = Z in world [m]: every point of the hand, the wrist and the arm must "
                  "stay above it (default: no plane check)");
  sub->add_option("--plane-clearance", o.plane_clearance_m, "Margin above the support plane [m]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--no-plane-check", o.no_plane_check, "Do not check the hand against the support plane");
  sub->add_option("--approach-distance", o.approach_distance_m,
                  "Pre-grasp distance back along the approach [m]; the hand's sweep from there to the grasp "
                  "(fingers at the maximum opening) must read free")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--no-approach-check", o.no_approach_check, "Do not check the approach sweep (pre-grasp to grasp)");
  sub->add_option("--alternative-poses", o.alternative_poses,
                  "When eq 109's best pose fails the plane or approach check, try this many other free poses of the "
                  "pair (larger eq 109 sum first) [1]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--lift-distance", o.lift_distance_m,
                  "Lift after closing along world +z [m]: the hand with the fingers at the expected width must stay "
                  "above the support plane and clear of the known occupied voxels outside --bbox while lifted")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--no-lift-check", o.no_lift_check, "Do not check the lift after closing");
  sub->add_flag("--no-wrist-check", o.no_wrist_check,
                "Do not check the gripper's wrist boxes (the last link and the flange) against the support plane and "
                "the known occupied voxels at the pre-grasp pose, along the approach and the lift");
  sub->add_flag("--no-arm-check", o.no_arm_check,
                "With --robot: do not check the arm's capsules at the IK solution against the support plane and the "
                "fused occupied voxels");
  sub->add_option("--nms-distance-m", o.nms_distance_m,
                  "Non-maximum suppression: grasps whose TCPs are closer than this [m] and rotations closer than "
                  "--nms-angle-deg are one grasp (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--nms-angle-deg", o.nms_angle_deg, "Non-maximum suppression angle [deg] (0: off)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--standoffs-m", o.standoffs_m,
                  "Finger depths along the approach tried per pair, comma-separated [m] (the TCP moves by d along "
                  "the approach; the best free one wins)")
      ->capture_default_str();
  sub->add_option("--robot", o.robot, "Check reachability with this robot: panda | jaco7 | jaco6 | model.yaml");
  sub->add_option("--robot-base", o.robot_base, "Robot base in world: x,y,z[,qx,qy,qz,qw] [m] (default identity)");
  sub->add_option("--collision-map", o.collision_map, "Joint-space collision map file (robot collision-map build)");
  sub->add_option("--map-min-distance", o.map_min_distance_rad,
                  "With --collision-map: also reject IK solutions whose nearest invalid surface cell is closer "
                  "than this [rad] (0: the map is not consulted); the exact joint-limit and self-collision "
                  "check of the solution always decides")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  // One name with its unit in every command (robot ik's); --ik-budget stays as a hidden alias.
  sub->add_option("--ik-time-budget-s", o.ik_budget_s, "IK time budget per grasp [s], in (0, 60]")
      ->check(numberAbove(0, 60))
      ->capture_default_str();
  addHiddenAlias(sub, "--ik-budget", "--ik-time-budget-s", o.ik_budget_s, numberAbove(0, 60));
  sub->add_option("--fc-lut", o.fc_lut,
                  "Force-closure table file (fc-lut --out); default: the cached default table, built once");
}

/// `--bbox x0,y0,z0,x1,y1,z1` [m]: finite, non-empty.
inline Eigen::AlignedBox3d parseTargetBox(const std::string& text) {
  const auto b = parseNumberList(text, "--bbox", 6);
  for (double v : b)
    if (!std::isfinite(v)) throwUsageError("--bbox", "every corner coordinate must be finite");
  const Eigen::Vector3d lo(b[0], b[1], b[2]), hi(b[3], b[4], b[5]);
  if ((hi.array() <= lo.array()).any()) throwUsageError("--bbox", "x1,y1,z1 must exceed x0,y0,z0 (empty box)");
  return Eigen::AlignedBox3d(lo, hi);
}

/// `--robot-base x,y,z[,qx,qy,qz,qw]`.
inline Eigen::Isometry3d parseRobotBase(const std::string& text) {
  if (text.empty()) return Eigen::Isometry3d::Identity();
  const auto v = parseNumberList(text, "--robot-base");
  if (v.size() == 3) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return T;
  }
  if (v.size() != 7) throwUsageError("--robot-base", "expected x,y,z or x,y,z,qx,qy,qz,qw");
  try {
    return transformFromXyzQuat({v[0], v[1], v[2]}, {v[3], v[4], v[5], v[6]}, "--robot-base", "quaternion");
  } catch (const DataError& e) {
    throwUsageError("--robot-base", e.what());
  }
}

/// Everything the planner needs besides the volume. Not movable: `reach` points at
/// `robot` and `map`.
struct GraspSetup {
  grasp::GraspParams params;
  grasp::GripperModel gripper;
  std::optional<robot::RobotModel> robot;
  std::optional<robot::CollisionMap> map;
  std::optional<grasp::Reachability> reach;
  std::optional<stats::FcLut> lut;
  GraspSetup() = default;
  GraspSetup(const GraspSetup&) = delete;
  GraspSetup& operator=(const GraspSetup&) = delete;
  const grasp::Reachability* reachability() const { return reach ? &*reach : nullptr; }
  /// The pre-grasp opening the gripper is checked (and drawn) at for a grasp of `width_m`.
  double openingFor(double width_m) const {
    return params.poses.open_to_max ? gripper.max_opening_m
                                    : std::min(gripper.max_opening_m, width_m + 2 * params.poses.opening_margin_m);
  }
};

/// Resolves the options (the LUT is loaded or built under the "fc_lut" stage).
inline void resolveGraspSetup(const GraspCliOptions& o, GlobalOptions& g, GraspSetup& s) {
  namespace fs = std::filesystem;
  grasp::GraspParams& p = s.params;
  p.evaluator = grasp::parseEvaluator(o.evaluator);
  p.max_grasps = o.top;
  p.max_pairs_resolved = o.max_pairs;
  p.pairs.p_threshold = o.p_threshold;
  p.poses.angle_step_rad = o.angle_step_deg * M_PI / 180.0;
  p.poses.open_to_max = !o.open_to_width;
  p.poses.opening_margin_m = o.opening_margin_m;
  if (o.pose_min_weight) p.poses.min_weight = *o.pose_min_weight;
  using Rule = grasp::PoseParams::LowWeightRule;
  p.poses.low_weight = o.low_weight_rule == "free"        ? Rule::Free
                       : o.low_weight_rule == "mean-sign" ? Rule::MeanSign
                                                          : Rule::Probability;
  p.poses.max_occupied_probability = o.max_occupied_probability;
  if (!(o.max_occupied_probability > 0 && o.max_occupied_probability < 1))
    throwUsageError("--max-occupied-probability", "must lie in (0, 1)");
  grasp::ExecutionParams& ex = p.execution;
  if (o.support_plane_z_m) {
    if (!std::isfinite(*o.support_plane_z_m)) throwUsageError("--support-plane-z", "must be finite");
    ex.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), *o.support_plane_z_m};
  }
  ex.plane_clearance_m = o.plane_clearance_m;
  ex.check_support_plane = !o.no_plane_check;
  ex.approach_distance_m = o.approach_distance_m;
  ex.check_approach = !o.no_approach_check;
  ex.check_arm = !o.no_arm_check;
  ex.lift_distance_m = o.lift_distance_m;
  ex.check_lift = !o.no_lift_check;
  ex.check_wrist = !o.no_wrist_check;
  ex.alternative_poses = o.alternative_poses;
  ex.nms_distance_m = o.nms_distance_m;
  ex.nms_angle_rad = o.nms_angle_deg * M_PI / 180.0;
  ex.standoffs_m = parseNumberList(o.standoffs_m, "--standoffs-m");
  if (ex.standoffs_m.empty()) throwUsageError("--standoffs-m", "give at least one depth (0: eq 109 alone)");
  for (double d : ex.standoffs_m)
    if (!std::isfinite(d) || std::abs(d) > 0.05)
      throwUsageError("--standoffs-m", "every depth must be finite, |d| <= 0.05 m");
  s.gripper = grasp::loadGripperByName(o.gripper, configDir());
  p.pairs.max_width_m = o.max_width_m ? std::min(*o.max_width_m, s.gripper.max_opening_m) : s.gripper.max_opening_m;
  p.cluster.contact_length_m = s.gripper.finger_contact_length_m;
  p.cluster.pad_width_m = s.gripper.finger_pad_width_m;
  if (!o.robot.empty()) {
    s.robot = robot::loadRobot(o.robot, configDir());
    // A robot without its own gripper config is refused (lib/robot mountedGripper): the
    // planner would mount another robot's hand on it.
    const std::string mounted = robot::mountedGripper(*s.robot);
    if (mounted != s.gripper.name)
      throwUsageError("--gripper", "'" + s.gripper.name + "' is not the gripper mounted on " + s.robot->name + " ('" +
                                       mounted + "')");
    s.reach.emplace();
    s.reach->robot = &*s.robot;
    s.reach->T_W_base = parseRobotBase(o.robot_base);
    s.reach->ik.seed = g.seed;
    s.reach->ik.time_budget_s = o.ik_budget_s;
    s.reach->map_min_distance_rad = o.map_min_distance_rad;
    if (!o.collision_map.empty()) {
      if (!fs::exists(o.collision_map)) throwDataError(o.collision_map, "", "collision map file not found");
      s.map = robot::loadCollisionMap(o.collision_map);
      robot::requireCollisionMapRobot(*s.map, *s.robot, o.collision_map);
      s.reach->map = &*s.map;
    }
  } else if (!o.robot_base.empty() || !o.collision_map.empty()) {
    throwUsageError(o.robot_base.empty() ? "--collision-map" : "--robot-base", "needs --robot");
  }
  {
    StageTimer::Scope t(&g.timer, "fc_lut");
    s.lut.emplace(grasp::loadOrBuildFcLut(o.fc_lut));
  }
  p.pairs.friction_angle_rad = s.lut->params().friction_angle_deg * M_PI / 180.0;
}

/// The resolved grasp parameters for the result JSON (the caller adds `fusion`).
inline nlohmann::json graspParametersJson(const GraspCliOptions& o, const GraspSetup& s) {
  nlohmann::json params = s.params.toJson();
  params["fc_lut"] = o.fc_lut.empty() ? nlohmann::json("cache") : nlohmann::json(o.fc_lut);
  params["fc_lut_friction_angle_deg"] = s.lut->params().friction_angle_deg;
  if (s.reach) {
    params["robot_base"] = toJson(s.reach->T_W_base);
    params["ik_time_budget_s"] = o.ik_budget_s;
    params["collision_map"] = o.collision_map;
    params["map_min_distance_rad"] = o.map_min_distance_rad;
  }
  return params;
}

/// `--support-plane auto|none|A,B,C,D` (`mode`) into setup.params.execution.support_plane;
/// returns the JSON record of the choice (the result's parameters.support_plane). auto: the
/// volume's file records no workspace plane, so the plane is fitted to the fused surface
/// outside the target box (RANSAC, lib/grasp support_plane.hpp); a fit that is not
/// accepted leaves no plane, with a warning naming `volume_name`. Shared by `grasp` and the
/// Python binding's plan_grasps(support_plane=).
inline nlohmann::json resolveSupportPlane(const std::string& mode, const std::string& volume_name,
                                          const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                                          const Eigen::AlignedBox3d& box, GraspSetup& setup) {
  grasp::ExecutionParams& ex = setup.params.execution;
  nlohmann::json j = {{"mode", mode}, {"source", nullptr}};
  if (ex.support_plane) {  // --support-plane-z
    if (mode != "auto" && mode != "none")
      throwUsageError("--support-plane", "give either --support-plane or --support-plane-z");
    j["mode"] = "given";
    j["source"] = "--support-plane-z";
  } else if (mode == "auto") {
    grasp::PlaneFitParams fit;
    fit.up = setup.params.poses.up;
    const grasp::PlaneFit f = grasp::fitSupportPlane(vol, fp, box, fit);
    j["source"] = "ransac";
    j["fit"] = {{"surface_points", f.points},
                {"inliers", f.inliers},
                {"distance_threshold_m", fit.distance_threshold_m},
                {"rejected", f.rejected.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.rejected)}};
    if (f.plane)
      ex.support_plane = f.plane;
    else
      spdlog::warn("{}: no support plane found ({}); the grasps are not checked against one", volume_name, f.rejected);
  } else if (mode != "none") {
    const auto v = parseNumberList(mode, "--support-plane", 4);
    ex.support_plane = grasp::planeFromCoefficients(Eigen::Vector4d(v[0], v[1], v[2], v[3]), "--support-plane");
    j["mode"] = "given";
    j["source"] = "--support-plane";
  }
  j["plane"] = ex.support_plane ? ex.support_plane->toJson() : nlohmann::json(nullptr);
  return j;
}

}  // namespace probgrasp::cli
