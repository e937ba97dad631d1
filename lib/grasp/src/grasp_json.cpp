// JSON of grasps, planner results and planner parameters (the `grasp` result body, CLI.md).
#include <cmath>

#include <nlohmann/json.hpp>

#include "probgrasp/grasp/planner.hpp"

namespace probgrasp::grasp {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json toJson(const Grasp& g) {
  nlohmann::json j;
  nlohmann::json pose;
  pose["position_m"] = vec(g.T_W_tcp.translation());
  const Eigen::Matrix3d R = g.T_W_tcp.linear();
  nlohmann::json r = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r.push_back(R(i, k));
  pose["rotation"] = r;
  // q and -q are the same rotation: w >= 0 so equal poses print equal quaternions.
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  pose["quaternion_xyzw"] = {q.x(), q.y(), q.z(), q.w()};
  pose["frame"] = "tcp";
  j["pose"] = pose;
  j["approach"] = vec(R.col(2));
  j["closing_axis"] = vec(R.col(1));
  j["width_m"] = g.width_m;
  nlohmann::json contacts = nlohmann::json::array();
  for (int s = 0; s < 2; ++s)
    contacts.push_back({{"position_m", vec(g.contact[s])}, {"normal", vec(g.normal[s])}, {"index", g.contact_index[s]},
                        {"finger", s == 0 ? "+y" : "-y"}});
  j["contacts"] = contacts;
  j["p_fc"] = g.p_fc;
  j["score"] = g.score;
  j["clearance_m"] = g.clearance_m;
  j["tsdf_sum"] = g.tsdf_sum;
  j["collision_free"] = g.collision_free;
  j["ik_ok"] = g.ik_ok;
  j["configuration_valid"] = g.configuration_valid;
  j["feasible"] = g.feasible;
  if (g.ik_ok) {
    nlohmann::json qj = nlohmann::json::array();
    for (int i = 0; i < g.q.size(); ++i) qj.push_back(g.q[i]);
    j["q_rad"] = qj;
  } else {
    j["q_rad"] = nullptr;
  }
  return j;
}

nlohmann::json toJson(const GraspResult& r) {
  nlohmann::json j;
  nlohmann::json grasps = nlohmann::json::array();
  for (const Grasp& g : r.grasps) grasps.push_back(toJson(g));
  j["grasps"] = grasps;
  nlohmann::json s;
  s["contacts"] = r.contacts.toJson();
  s["pairs"] = r.pairs;
  s["pairs_resolved"] = r.pairs_resolved;
  s["collision_free"] = r.collision_free;
  s["reachable"] = r.reachable;
  s["best_p_fc"] = r.best_p_fc;
  s["pose_min_weight"] = r.pose_min_weight;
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
                {"above_grid", pairs.above_grid == stats::RatioAboveGrid::Clamp ? "clamp" : "zero"},
                {"friction_angle_rad", pairs.friction_angle_rad}};
  j["poses"] = {{"angle_step_rad", poses.angle_step_rad},
                {"up", vec(poses.up)},
                {"open_to_max", poses.open_to_max},
                {"opening_margin_m", poses.opening_margin_m},
                {"outside_is_occupied", poses.outside_is_occupied},
                {"min_weight", poses.min_weight}};
  j["energy"] = {{"kappa_n_per_m", energy.kappa_n_per_m}};
  j["cluster"] = {{"sigma_per_pair", cluster.sigma},
                  {"contact_length_m", cluster.contact_length_m},
                  {"pad_width_m", cluster.pad_width_m}};
  return j;
}

}  // namespace probgrasp::grasp
