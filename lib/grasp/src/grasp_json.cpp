// JSON of grasps, planner results and planner parameters (the `grasp` result body, CLI.md).
#include <cmath>

#include <nlohmann/json.hpp>

#include "probgrasp/grasp/planner.hpp"

namespace probgrasp::grasp {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A pose as position, row-major rotation and quaternion (w >= 0: q and -q are the same
// rotation, so equal poses print equal quaternions).
nlohmann::json poseJson(const Eigen::Isometry3d& T) {
  nlohmann::json pose;
  pose["position_m"] = vec(T.translation());
  const Eigen::Matrix3d R = T.linear();
  nlohmann::json r = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r.push_back(R(i, k));
  pose["rotation"] = r;
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  pose["quaternion_xyzw"] = {q.x(), q.y(), q.z(), q.w()};
  return pose;
}

nlohmann::json optionalBool(const std::optional<bool>& b) { return b ? nlohmann::json(*b) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json toJson(const Grasp& g, const Eigen::Isometry3d& T_F_W, const std::string& frame) {
  nlohmann::json j;
  const Eigen::Isometry3d T_tcp = T_F_W * g.T_W_tcp;
  // `pose` is the TCP frame (the CLI.md key); tcp_pose repeats it next to the flange and
  // pre-grasp poses, all in `frame`.
  nlohmann::json pose = poseJson(T_tcp);
  pose["frame"] = "tcp";
  pose["reference_frame"] = frame;
  j["pose"] = pose;
  j["frame"] = frame;
  j["tcp_pose"] = poseJson(T_tcp);
  j["flange_pose"] = poseJson(T_F_W * g.T_W_flange);
  j["pregrasp_pose"] = poseJson(T_F_W * g.T_W_pregrasp);
  j["approach_distance_m"] = g.approach_distance_m;
  j["approach"] = vec(T_tcp.linear().col(2));
  j["closing_axis"] = vec(T_tcp.linear().col(1));
  j["width_m"] = g.width_m;
  j["opening_m"] = g.opening_m;
  j["expected_width_m"] = g.width_m;
  j["standoff_m"] = g.standoff_m;
  nlohmann::json contacts = nlohmann::json::array();
  for (int s = 0; s < 2; ++s)
    contacts.push_back({{"position_m", vec(T_F_W * g.contact[s])},
                        {"normal", vec(T_F_W.linear() * g.normal[s])},
                        {"index", g.contact_index[s]},
                        {"finger", s == 0 ? "+y" : "-y"}});
  j["contacts"] = contacts;
  // Each evaluator's own score under its own name; p_fc only where it was computed.
  j["p_fc"] = g.p_fc ? nlohmann::json(*g.p_fc) : nlohmann::json(nullptr);
  if (g.evaluator == Evaluator::AntipodalEnergy)
    j["energy"] = g.score > 0 ? nlohmann::json(1.0 / g.score) : nlohmann::json(nullptr);
  if (g.evaluator == Evaluator::Cluster) j["cluster_score"] = g.score;
  j["score"] = g.score;
  j["clearance_m"] = g.clearance_m;
  j["tsdf_sum"] = g.tsdf_sum;
  j["collision_free"] = g.collision_free;
  const bool robot = g.checks.ik.has_value();
  j["ik_ok"] = robot ? nlohmann::json(g.ik_ok) : nlohmann::json(nullptr);
  j["configuration_valid"] = g.checks.joint_valid ? nlohmann::json(*g.checks.joint_valid) : nlohmann::json(nullptr);
  j["feasible"] = g.feasible;
  j["checks"] = {{"hand_free", g.checks.hand_free},
                 {"support_plane", optionalBool(g.checks.support_plane)},
                 {"wrist", optionalBool(g.checks.wrist)},
                 {"approach", optionalBool(g.checks.approach)},
                 {"lift", optionalBool(g.checks.lift)},
                 {"ik", optionalBool(g.checks.ik)},
                 {"joint_valid", optionalBool(g.checks.joint_valid)},
                 {"arm_environment", optionalBool(g.checks.arm_environment)}};
  if (g.ik_ok) {
    nlohmann::json qj = nlohmann::json::array();
    for (int i = 0; i < g.q.size(); ++i) qj.push_back(g.q[i]);
    j["q_rad"] = qj;
  } else {
    j["q_rad"] = nullptr;
  }
  return j;
}

nlohmann::json toJson(const GraspResult& r, const Eigen::Isometry3d& T_F_W, const std::string& frame) {
  nlohmann::json j;
  nlohmann::json grasps = nlohmann::json::array();
  for (const Grasp& g : r.grasps) grasps.push_back(toJson(g, T_F_W, frame));
  j["grasps"] = grasps;
  j["frame"] = frame;
  const std::string why = r.emptyReason();
  j["reason"] = why.empty() ? nlohmann::json(nullptr) : nlohmann::json(why);
  nlohmann::json s;
  s["contacts"] = r.contacts.toJson();
  s["pairs"] = r.pairs;
  s["pairs_resolved"] = r.pairs_resolved;
  s["collision_free"] = r.collision_free;
  s["reachable"] = r.reachability_checked ? nlohmann::json(r.reachable) : nlohmann::json(nullptr);
  s["best_p_fc"] = r.evaluator == Evaluator::Probabilistic ? nlohmann::json(r.best_p_fc) : nlohmann::json(nullptr);
  s["pose_min_weight"] = r.pose_min_weight;
  s["suppressed"] = r.suppressed;
  s["removed"] = r.removed;
  s["first_removal"] = r.first_removal.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.first_removal);
  s["grasps"] = r.grasps.size();
  size_t feasible = 0;
  for (const Grasp& g : r.grasps) feasible += g.feasible ? 1 : 0;
  s["feasible"] = feasible;
  j["stats"] = s;
  return j;
}

nlohmann::json GraspParams::toJson() const {
  nlohmann::json j;
  j["evaluator"] = evaluatorName(evaluator);
  j["max_grasps"] = max_grasps;
  j["max_pairs_resolved"] = max_pairs_resolved;
  j["contacts"] = {{"theta_up_rad", contacts.theta_up_rad},
                   {"theta_n_rad", contacts.theta_n_rad},
                   {"up", vec(contacts.up)},
                   {"semi_horizontal", contacts.semi_horizontal},
                   {"neighbour_consistency", contacts.neighbour_consistency},
                   {"apply_threshold", contacts.apply_threshold}};
  j["pairs"] = {{"max_width_m", pairs.max_width_m},
                {"min_width_m", pairs.min_width_m},
                {"p_threshold", pairs.p_threshold},
                {"above_grid", "clamp"},  // stats::FcLut::clampRatio, the one rule
                {"friction_angle_rad", pairs.friction_angle_rad}};
  j["poses"] = {{"angle_step_rad", poses.angle_step_rad},
                {"up", vec(poses.up)},
                {"open_to_max", poses.open_to_max},
                {"opening_margin_m", poses.opening_margin_m},
                {"outside_is_occupied", poses.outside_is_occupied},
                {"min_weight", poses.min_weight},
                {"low_weight", poses.low_weight == PoseParams::LowWeightRule::Free       ? "free"
                               : poses.low_weight == PoseParams::LowWeightRule::MeanSign ? "mean_sign"
                                                                                         : "probability"},
                {"max_occupied_probability", poses.max_occupied_probability}};
  j["execution"] = {
      {"support_plane", execution.support_plane ? execution.support_plane->toJson() : nlohmann::json(nullptr)},
      {"plane_clearance_m", execution.plane_clearance_m},
      {"check_support_plane", execution.check_support_plane},
      {"approach_distance_m", execution.approach_distance_m},
      {"check_approach", execution.check_approach},
      {"approach_unknown_blocks", execution.approach_unknown_blocks},
      {"alternative_poses", execution.alternative_poses},
      {"lift_distance_m", execution.lift_distance_m},
      {"check_lift", execution.check_lift},
      {"check_wrist", execution.check_wrist},
      {"check_arm", execution.check_arm},
      {"nms_distance_m", execution.nms_distance_m},
      {"nms_angle_rad", execution.nms_angle_rad},
      {"standoffs_m", execution.standoffs_m}};
  j["energy"] = {{"kappa_n_per_m", energy.kappa_n_per_m}};
  j["cluster"] = {{"sigma_per_pair", cluster.sigma},
                  {"contact_length_m", cluster.contact_length_m},
                  {"pad_width_m", cluster.pad_width_m}};
  return j;
}

}  // namespace probgrasp::grasp
