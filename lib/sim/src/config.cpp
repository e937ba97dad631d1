#include "probgrasp/sim/config.hpp"

#include <functional>
#include <map>

#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"

namespace probgrasp::sim {
namespace {

using Setter = std::function<void(const YAML::Node&)>;

template <class T>
Setter set(T& field) {
  return [&field](const YAML::Node& n) { field = n.as<T>(); };
}
Setter setVec2(Eigen::Vector2d& v) {
  return [&v](const YAML::Node& n) {
    if (!n.IsSequence() || n.size() != 2) throw YAML::Exception(n.Mark(), "expected [x, y]");
    v = Eigen::Vector2d(n[0].as<double>(), n[1].as<double>());
  };
}

void readSection(const YAML::Node& root, const std::string& name, const std::map<std::string, Setter>& keys,
                 const std::string& path) {
  const YAML::Node sec = root[name];
  if (!sec) return;
  if (!sec.IsMap()) throwDataError(path, name, "must be a map");
  for (const auto& kv : sec) {
    const std::string key = kv.first.as<std::string>();
    const auto it = keys.find(key);
    if (it == keys.end()) throwDataError(path, name + "." + key, "unknown key");
    try {
      it->second(kv.second);
    } catch (const YAML::Exception& e) {
      throwDataError(path, name + "." + key, "bad value: " + e.msg);
    }
  }
}

}  // namespace

SimConfig loadSimConfig(const std::string& path, const SimConfig& defaults) {
  SimConfig c = defaults;
  // loadYamlFile: a parse error or a duplicated key names the file and line.
  const YAML::Node root = loadYamlFile(path);
  if (root && !root.IsNull() && !root.IsMap()) throwDataError(path, "", "expected a map of sections");
  for (const auto& kv : root) {
    const std::string s = kv.first.as<std::string>();
    if (s != "loop" && s != "physics" && s != "scene" && s != "start_view" && s != "fusion" && s != "arm")
      throwDataError(path, s, "unknown section (expected loop, physics, scene, start_view, fusion, arm)");
  }
  LoopParams& l = c.loop;
  std::string resolution;
  readSection(root, "loop",
              {{"resolution", set(resolution)},
               {"focal_vga_px", set(l.focal_vga_px)},
               {"depth_unit_m", set(l.depth_unit_m)},
               {"max_render_depth_m", set(l.max_render_depth_m)},
               {"sensor_rate_hz", set(l.sensor_rate_hz)},
               {"policy_rate_hz", set(l.policy_rate_hz)},
               {"control_rate_hz", set(l.control_rate_hz)},
               {"linear_speed_m_s", set(l.linear_speed_m_s)},
               {"view_candidates", set(l.view_candidates)},
               {"max_views", set(l.max_views)},
               {"p_threshold", set(l.p_threshold)},
               {"workspace_size_m", set(l.workspace_size_m)},
               {"workspace_below_table_m", set(l.workspace_below_table_m)},
               {"bbox_margin_m", set(l.bbox_margin_m)},
               {"sensor_noise", set(l.sensor_noise)},
               {"nbv_theta_deg", set(l.nbv_theta_deg)},
               {"open_to_max", set(l.open_to_max)},
               {"explain_abort", set(l.explain_abort)},
               {"outside_is_occupied", set(l.outside_is_occupied)},
               {"table_plane", set(l.table_plane)},
               {"table_clearance_m", set(l.table_clearance_m)},
               {"standoffs_m", set(l.standoffs_m)},
               {"approach_check", set(l.approach_check)}},
              path);
  if (!resolution.empty()) {
    if (resolution == "640x480")
      l.width_px = 640, l.height_px = 480;
    else if (resolution == "320x240")
      l.width_px = 320, l.height_px = 240;
    else
      throwDataError(path, "loop.resolution", "expected 640x480 or 320x240, got '" + resolution + "'");
  }
  PhysicsParams& p = c.physics;
  std::string combine;
  readSection(root, "physics",
              {{"object_friction", set(p.object_friction)},
               {"finger_friction", set(p.finger_friction)},
               {"friction_combine", set(combine)},
               {"finger_pair_friction", set(p.finger_pair_friction)},
               {"table_friction", set(p.table_friction)},
               {"grip_force_n", set(p.grip_force_n)},
               {"finger_mass_kg", set(p.finger_mass_kg)},
               {"closing_speed_m_s", set(p.closing_speed_m_s)},
               {"close_time_s", set(p.close_time_s)},
               {"pre_grasp_distance_m", set(p.pre_grasp_distance_m)},
               {"approach_speed_m_s", set(p.approach_speed_m_s)},
               {"lift_m", set(p.lift_m)},
               {"lift_speed_m_s", set(p.lift_speed_m_s)},
               {"hold_s", set(p.hold_s)},
               {"time_step_s", set(p.time_step_s)},
               {"gravity_m_s2", set(p.gravity_m_s2)},
               {"settle_time_s", set(p.settle_time_s)}},
              path);
  if (!combine.empty()) {
    try {
      p.friction_combine = parseFrictionCombine(combine, "physics.friction_combine");
    } catch (const UsageError& e) {
      throwDataError(path, "physics.friction_combine", e.what());
    }
  }
  SceneParams& s = c.scene;
  readSection(root, "scene",
              {{"table_top_z_m", set(s.table_top_z_m)},
               {"table_centre_xy_m", setVec2(s.table_centre_xy_m)},
               {"table_size_m", setVec2(s.table_size_m)},
               {"table_thickness_m", set(s.table_thickness_m)},
               {"region_centre_xy_m", setVec2(s.region_centre_xy_m)},
               {"single_half_extent_m", setVec2(s.single_half_extent_m)},
               {"clutter_half_extent_m", setVec2(s.clutter_half_extent_m)},
               {"ycb_objects", set(s.ycb_objects)},
               {"ycb_root", set(s.ycb_root)},
               {"clutter_objects", set(s.clutter_objects)},
               {"box_side_min_m", set(s.box_side_min_m)},
               {"box_side_max_m", set(s.box_side_max_m)},
               {"radius_min_m", set(s.radius_min_m)},
               {"radius_max_m", set(s.radius_max_m)},
               {"height_min_m", set(s.height_min_m)},
               {"height_max_m", set(s.height_max_m)},
               {"density_kg_m3", set(s.density_kg_m3)},
               {"clutter_gap_m", set(s.clutter_gap_m)},
               {"clutter_max_attempts", set(s.clutter_max_attempts)},
               {"settle_time_s", set(s.settle_time_s)}},
              path);
  StartView& v = c.start;
  readSection(root, "start_view",
              {{"theta_deg", set(v.theta_deg)},
               {"phi_deg", set(v.phi_deg)},
               {"distance_m", set(v.distance_m)},
               {"theta_jitter_deg", set(v.theta_jitter_deg)},
               {"phi_jitter_deg", set(v.phi_jitter_deg)},
               {"distance_jitter_m", set(v.distance_jitter_m)}},
              path);
  ArmParams& a = c.arm;
  readSection(root, "arm",
              {{"alpha", set(a.alpha)},
               {"beta", set(a.beta)},
               {"d_thr_rad", set(a.d_thr_rad)},
               {"knn_k", set(a.knn_k)},
               {"goal_tolerance_m", set(a.goal_tolerance_m)},
               {"start_rolls", set(a.start_rolls)},
               {"start_ik_budget_s", set(a.start_ik_budget_s)},
               {"start_max_retreat_m", set(a.start_max_retreat_m)},
               {"start_max_tilt_deg", set(a.start_max_tilt_deg)},
               {"collision_map_step_deg", set(a.collision_map_step_deg)},
               {"path_time_budget_s", set(a.path.time_budget_s)},
               {"path_max_iterations", set(a.path.max_iterations)},
               {"path_check_step_rad", set(a.path.check_step_rad)},
               {"path_clearance_m", set(a.path.clearance_m)},
               {"path_limit_margin_rad", set(a.path.limit_margin_rad)},
               {"path_range_rad", set(a.path.range_rad)},
               {"path_goal_ik_attempts", set(a.path.goal_ik_attempts)},
               {"path_goal_ik_budget_s", set(a.path.goal_ik_budget_s)}},
              path);
  try {
    c.arm.validate(path);
    c.loop.validate(path);
    c.physics.validate(path);
    c.scene.validate(path);
  } catch (const UsageError& e) {
    throwDataError(path, "", e.what());
  }
  return c;
}

}  // namespace probgrasp::sim
