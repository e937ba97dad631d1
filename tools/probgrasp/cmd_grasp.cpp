// `probgrasp grasp --volume V.pgv --bbox x0,y0,z0,x1,y1,z1 --out G.json` (CLI.md): plan
// 6-DOF parallel-jaw grasps on a fused volume for the object inside the box (thesis 5.1-5.3,
// or the baselines of 2.1.6 / 2.2.6 with --evaluator).
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/robot/collision_map.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct GraspOptions {
  std::string volume, bbox, out, evaluator = "probabilistic", gripper = "panda_hand", robot, robot_base,
                                  collision_map, fc_lut, out_mesh;
  int top = 10;
  double p_threshold = 0.85;
  int max_pairs = 2000;
  double angle_step_deg = 10.0;
  bool open_to_width = false;
  double opening_margin_m = 0.01;
  double ik_budget_s = 0.005;
  double map_min_distance_rad = 0.0;
  std::optional<double> max_width_m;
};

// The fusion parameters the volume was fused with, from its metadata. Keys this build does
// not know (a newer writer) are skipped; a known key with a bad value is an error.
fusion::FusionParams fusionParamsOf(const fusion::TsdfVolume& vol, const std::string& path) {
  if (!vol.metadata.contains("parameters") || !vol.metadata["parameters"].is_object())
    throwDataError(path, "metadata.parameters", "missing: write volumes with probgrasp fuse --out-volume");
  fusion::FusionParams fp;
  for (const auto& [key, value] : vol.metadata["parameters"].items()) {
    try {
      fusion::applyFusionConfig(fp, nlohmann::json{{key, value}}, path + ": metadata.parameters");
    } catch (const DataError& e) {
      if (std::string(e.what()).find("unknown fusion parameter") == std::string::npos) throw;
      spdlog::debug("{}: metadata.parameters.{} not used by this build", path, key);
    }
  }
  return fp;
}

Eigen::AlignedBox3d parseBox(const std::string& text, const fusion::TsdfVolume& vol) {
  const auto b = parseNumberList(text, "--bbox", 6);
  for (double v : b)
    if (!std::isfinite(v)) throwUsageError("--bbox", "every corner coordinate must be finite");
  const Eigen::Vector3d lo(b[0], b[1], b[2]), hi(b[3], b[4], b[5]);
  if ((hi.array() <= lo.array()).any()) throwUsageError("--bbox", "x1,y1,z1 must exceed x0,y0,z0 (empty box)");
  const Eigen::AlignedBox3d box(lo, hi);
  if (!box.intersects(vol.box())) throwUsageError("--bbox", "the box does not overlap the volume's bounds");
  return box;
}

Eigen::Isometry3d parseBase(const std::string& text) {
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

void runGrasp(const GraspOptions& o, GlobalOptions& g) {
  grasp::GraspParams p;
  p.evaluator = grasp::parseEvaluator(o.evaluator);
  p.max_grasps = o.top;
  p.max_pairs_resolved = o.max_pairs;
  p.pairs.p_threshold = o.p_threshold;
  p.poses.angle_step_rad = o.angle_step_deg * M_PI / 180.0;
  p.poses.open_to_max = !o.open_to_width;
  p.poses.opening_margin_m = o.opening_margin_m;
  if (!o.volume.empty() && !fs::exists(o.volume)) throwDataError(o.volume, "", "volume file not found");
  const grasp::GripperModel gripper = grasp::loadGripperByName(o.gripper, configDir());
  p.pairs.max_width_m = o.max_width_m ? std::min(*o.max_width_m, gripper.max_opening_m) : gripper.max_opening_m;
  p.cluster.contact_length_m = gripper.finger_contact_length_m;
  p.cluster.pad_width_m = gripper.finger_pad_width_m;

  std::unique_ptr<fusion::TsdfVolume> vol;
  {
    StageTimer::Scope s(&g.timer, "load");
    vol = fusion::loadVolume(o.volume);
  }
  const fusion::FusionParams fp = fusionParamsOf(*vol, o.volume);
  const Eigen::AlignedBox3d box = parseBox(o.bbox, *vol);

  std::optional<robot::RobotModel> robot;
  std::optional<robot::CollisionMap> map;
  std::optional<grasp::Reachability> reach;
  if (!o.robot.empty()) {
    robot = robot::loadRobot(o.robot, configDir());
    reach.emplace();
    reach->robot = &*robot;
    reach->T_W_base = parseBase(o.robot_base);
    reach->ik.seed = g.seed;
    reach->ik.time_budget_s = o.ik_budget_s;
    reach->map_min_distance_rad = o.map_min_distance_rad;
    if (!o.collision_map.empty()) {
      if (!fs::exists(o.collision_map)) throwDataError(o.collision_map, "", "collision map file not found");
      map = robot::loadCollisionMap(o.collision_map);
      reach->map = &*map;
    }
  } else if (!o.robot_base.empty() || !o.collision_map.empty()) {
    throwUsageError(o.robot_base.empty() ? "--collision-map" : "--robot-base", "needs --robot");
  }

  std::optional<stats::FcLut> lut;
  {
    StageTimer::Scope s(&g.timer, "fc_lut");
    lut.emplace(grasp::loadOrBuildFcLut(o.fc_lut));
  }
  p.pairs.friction_angle_rad = lut->params().friction_angle_deg * M_PI / 180.0;

  grasp::GraspResult r;
  {
    StageTimer::Scope s(&g.timer, "plan");
    r = grasp::planGrasps(*vol, fp, box, gripper, *lut, p, reach ? &*reach : nullptr, &g.timer);
  }

  if (!o.out_mesh.empty()) {
    // The gripper at each reported grasp, at its pre-grasp opening, in world.
    TriangleMesh merged;
    for (const grasp::Grasp& gr : r.grasps) {
      const double opening =
          p.poses.open_to_max ? gripper.max_opening_m
                              : std::min(gripper.max_opening_m, gr.width_m + 2 * p.poses.opening_margin_m);
      merged.append(gripper.mesh(opening).transformed(gr.T_W_tcp));
    }
    StageTimer::Scope s(&g.timer, "write_mesh");
    geometry::writeMeshPly(merged, o.out_mesh);
  }

  nlohmann::json j = grasp::toJson(r);
  j["command"] = "grasp";
  j["volume"] = o.volume;
  j["variant"] = vol->metadata.value("variant", "");
  j["bbox_m"] = {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z()};
  j["gripper"] = gripper.name;
  j["robot"] = robot ? nlohmann::json(robot->name) : nlohmann::json(nullptr);
  nlohmann::json params = p.toJson();
  params["fusion"] = fp.toJson();
  params["fc_lut"] = o.fc_lut.empty() ? nlohmann::json("cache") : nlohmann::json(o.fc_lut);
  params["fc_lut_friction_angle_deg"] = lut->params().friction_angle_deg;
  if (reach) {
    params["robot_base"] = toJson(reach->T_W_base);
    params["ik_time_budget_s"] = o.ik_budget_s;
    params["collision_map"] = o.collision_map;
    params["map_min_distance_rad"] = o.map_min_distance_rad;
  }
  j["parameters"] = params;
  if (!o.out_mesh.empty()) j["mesh"] = o.out_mesh;
  emitResult(j, o.out, g);
}

void registerGrasp(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<GraspOptions>();
  auto* sub = app.add_subcommand("grasp", "Sample and rank parallel-jaw grasps on a fused volume (thesis 5.1-5.3)");
  sub->add_option("--volume", o->volume, "Volume file written by fuse --out-volume (.pgv)")->required();
  sub->add_option("--bbox", o->bbox, "Target box x0,y0,z0,x1,y1,z1 in world [m]")->required();
  sub->add_option("--out", o->out, "Write the JSON result here (default: stdout)");
  sub->add_option("--evaluator", o->evaluator, "probabilistic | antipodal-energy | cluster")->capture_default_str();
  sub->add_option("--top", o->top, "Number of grasps to report, K [1]")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--p-threshold", o->p_threshold, "Force-closure probability threshold P_thr (eq 107) [1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--gripper", o->gripper, "configs/grippers/NAME.yaml or a path to a gripper YAML")->capture_default_str();
  sub->add_option("--max-width", o->max_width_m, "Widest contact pair [m] (default: the gripper's maximum opening)");
  sub->add_option("--max-pairs", o->max_pairs, "Pose resolutions tried at most [1]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--angle-step", o->angle_step_deg, "Approach angle step on the half circle [deg]")
      ->check(CLI::Range(0.1, 180.0))
      ->capture_default_str();
  sub->add_flag("--open-to-width", o->open_to_width,
                "Pre-grasp opening = pair width + 2 * --opening-margin instead of the maximum opening");
  sub->add_option("--opening-margin", o->opening_margin_m, "Margin per finger with --open-to-width [m]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--robot", o->robot, "Check reachability with this robot: panda | jaco7 | jaco6 | model.yaml");
  sub->add_option("--robot-base", o->robot_base, "Robot base in world: x,y,z[,qx,qy,qz,qw] [m] (default identity)");
  sub->add_option("--collision-map", o->collision_map, "Joint-space collision map file (robot collision-map build)");
  sub->add_option("--map-min-distance", o->map_min_distance_rad,
                  "With --collision-map: valid when the nearest invalid cell is farther than this [rad]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--ik-budget", o->ik_budget_s, "IK time budget per grasp [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--fc-lut", o->fc_lut,
                  "Force-closure table file (fc-lut --out); default: the cached default table, built once");
  sub->add_option("--out-mesh", o->out_mesh, "Write the gripper meshes at the reported grasps as one PLY");
  sub->callback([o, &g] { setAction([o, &g] { runGrasp(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(grasp, registerGrasp);

}  // namespace probgrasp::cli
