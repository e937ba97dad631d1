// `probgrasp nbv --volume V.pgv --bbox x0,y0,z0,x1,y1,z1 --camera-pose P.txt [--robot R]
// [--gain G] --out N.json` (CLI.md): the next best view of thesis 4.3 for the object in
// the box, seen from the current camera pose.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "cli_common.hpp"
#include "flag_alias.hpp"
#include "grasp_options.hpp"
#include "probgrasp/calib/calib_data.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/ply_export.hpp"
#include "probgrasp/explore/next_best_view.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "volume_inputs.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct NbvOptions {
  std::string volume, bbox, camera_pose, out, out_ply, gain = "average-entropy", explore_config, intrinsics;
  std::string robot, robot_base, q, hand_eye, theta;
  std::optional<double> gamma, radius_m, min_range_m, resolution_factor, prior_variance;
  std::optional<int> phi_count;
  double ik_budget_s = 0.005, table_height_m = NAN, limit_margin_rad = 0.05, min_manipulability = 0.02;
  double frustum_depth_m = 0.08;
};

nlohmann::json jsonOfYamlFile(const std::string& path) {
  if (!fs::exists(path)) throwDataError(path, "", "explore config not found");
  try {
    return yamlToJson(YAML::LoadFile(path));
  } catch (const YAML::Exception& e) {
    throwDataError(path, "line " + std::to_string(e.mark.line + 1), "invalid YAML: " + e.msg);
  }
}

// configs/explore/nbv.yaml (or --explore-config), then --config's explore section, then flags.
void resolveParams(const NbvOptions& o, const GlobalOptions& g, explore::PlannerParams& p, Intrinsics& sensor) {
  sensor = explore::defaultSensorIntrinsics();
  const std::string file = o.explore_config.empty() ? configDir() + "/explore/nbv.yaml" : o.explore_config;
  if (!o.explore_config.empty() || fs::exists(file)) explore::applyExploreConfig(p, sensor, jsonOfYamlFile(file), file);
  if (const auto section = configValue(g, "explore"))
    explore::applyExploreConfig(p, sensor, yamlToJson(*section), g.config_path + ": explore");
  if (!o.theta.empty()) p.candidates.theta_deg = parseNumberList(o.theta, "--theta");
  if (o.phi_count) p.candidates.phi_count = *o.phi_count;
  if (o.radius_m) p.candidates.radius_m = *o.radius_m;
  if (o.min_range_m) p.candidates.min_range_m = *o.min_range_m;
  if (o.resolution_factor) p.resolution_factor = *o.resolution_factor;
  if (o.gamma) p.gamma = *o.gamma;
  if (o.prior_variance) p.prior_variance = *o.prior_variance;
  if (!o.intrinsics.empty()) {
    const calib::CameraCalibration cam = calib::readCameraIntrinsics(o.intrinsics);
    if (cam.k.width <= 0 || cam.k.height <= 0)
      throwDataError(o.intrinsics, "width", "the sensor size (width, height) is needed");
    sensor = cam.k;
  }
}

// Library parameter names -> the flags that set them (CLI.md: errors name the flag).
std::string flagOf(const std::string& what) {
  static const std::pair<const char*, const char*> names[] = {{"bbox:", "--bbox"},
                                                              {"camera_pose:", "--camera-pose"},
                                                              {"theta_deg:", "--theta"},
                                                              {"phi_count:", "--phi-count"},
                                                              {"radius_m:", "--radius"},
                                                              {"min_range_m:", "--min-range"},
                                                              {"gamma:", "--gamma"},
                                                              {"resolution_factor:", "--resolution-factor"},
                                                              {"prior_variance:", "--prior-variance"}};
  for (const auto& [field, flag] : names)
    if (what.rfind(field, 0) == 0) return std::string(flag) + what.substr(std::string(field).size() - 1);
  return what;
}

// Candidate frusta as points along their edges; the PLY's `sigma` field (and the jet colour)
// is the utility scaled to [0, 1] over the candidates (Fig 34).
void writeFrusta(const std::string& path, const explore::NbvResult& r, const Intrinsics& k, double depth_m) {
  double u_min = INFINITY, u_max = -INFINITY;
  for (const auto& c : r.candidates) {
    u_min = std::min(u_min, c.utility);
    u_max = std::max(u_max, c.utility);
  }
  eval::ColouredCloud cloud;
  for (const auto& c : r.candidates) {
    const double t = u_max > u_min ? (c.utility - u_min) / (u_max - u_min) : 1.0;
    const Transform& T = c.view.T_W_C;
    const Eigen::Vector3d apex = T.translation();
    Eigen::Vector3d corner[4];
    const double us[4] = {-0.5, k.width - 0.5, k.width - 0.5, -0.5},
                 vs[4] = {-0.5, -0.5, k.height - 0.5, k.height - 0.5};
    for (int i = 0; i < 4; ++i)
      corner[i] = T * (depth_m * Eigen::Vector3d((us[i] - k.cx) / k.fx, (vs[i] - k.cy) / k.fy, 1.0));
    auto edge = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.001)));
      for (int s = 0; s <= n; ++s) {
        cloud.points.push_back((a + (b - a) * (double(s) / n)).cast<float>());
        cloud.sigma.push_back(t);
        cloud.error_m.push_back(0.0);
      }
    };
    for (int i = 0; i < 4; ++i) {
      edge(apex, corner[i]);
      edge(corner[i], corner[(i + 1) % 4]);
    }
  }
  eval::writeColouredPly(path, cloud, eval::ColourBy::Sigma, 0.002, 1.0);
}

void runNbv(const NbvOptions& o, GlobalOptions& g) {
  if (!fs::exists(o.volume)) throwDataError(o.volume, "", "volume file not found");
  if (!fs::exists(o.camera_pose)) throwDataError(o.camera_pose, "", "camera pose file not found");
  const explore::GainKind gain = explore::parseGainKind(o.gain, "--gain");
  explore::PlannerParams params;
  Intrinsics sensor;
  resolveParams(o, g, params, sensor);
  std::unique_ptr<fusion::TsdfVolume> vol;
  {
    StageTimer::Scope s(&g.timer, "load");
    vol = fusion::loadVolume(o.volume);
  }
  const fusion::FusionParams fp = fusionParamsOf(*vol, o.volume);
  const Eigen::AlignedBox3d bbox = parseTargetBox(o.bbox);
  const Transform T_W_C = calib::readPoseFile(o.camera_pose);

  std::optional<robot::RobotModel> model;
  explore::RobotState robot;
  if (!o.robot.empty()) {
    model = robot::loadRobot(o.robot, configDir());
    robot.model = &*model;
    robot.T_W_B = parseRobotBase(o.robot_base);
    if (!o.q.empty()) {
      const auto v = parseNumberList(o.q, "--q", static_cast<size_t>(model->dof()));
      robot.q = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    }
    if (!o.hand_eye.empty()) robot.T_E_C = calib::readPoseFile(o.hand_eye);
    robot.validity.table_height_m = o.table_height_m;
    robot.validity.limit_margin_rad = o.limit_margin_rad;
    robot.validity.min_manipulability = o.min_manipulability;
    robot.ik.time_budget_s = o.ik_budget_s;
    robot.ik.seed = g.seed;
  } else if (!o.robot_base.empty() || !o.q.empty() || !o.hand_eye.empty()) {
    throwUsageError(!o.robot_base.empty() ? "--robot-base" : !o.q.empty() ? "--q" : "--hand-eye", "needs --robot");
  }

  explore::NbvResult r;
  try {
    std::optional<explore::ViewPlanner> planner;
    {
      StageTimer::Scope s(&g.timer, "prepare");
      planner.emplace(explore::GridGeometry::of(*vol), bbox, sensor, params);
    }
    StageTimer::Scope s(&g.timer, "plan");
    r = planner->plan(*vol, fp, T_W_C, gain, robot.model ? &robot : nullptr);
  } catch (const UsageError& e) {
    throwUsageError("", flagOf(e.what()));
  }
  if (!o.out_ply.empty()) {
    StageTimer::Scope s(&g.timer, "write_ply");
    writeFrusta(o.out_ply, r, sensor, o.frustum_depth_m);
  }

  nlohmann::json j = explore::toJson(r, fp.variant);
  j["command"] = "nbv";
  j["volume"] = o.volume;
  j["variant"] = fusion::variantName(fp.variant);
  j["bbox_m"] = {bbox.min().x(), bbox.min().y(), bbox.min().z(), bbox.max().x(), bbox.max().y(), bbox.max().z()};
  j["camera_pose"] = toJson(T_W_C);
  j["robot"] = model ? nlohmann::json(model->name) : nlohmann::json(nullptr);
  nlohmann::json p = params.toJson();
  p["sensor"] = toJson(sensor);
  if (model) {
    p["robot_base"] = toJson(robot.T_W_B);
    p["hand_eye"] = robot.T_E_C ? toJson(*robot.T_E_C) : nlohmann::json("model camera frame");
    p["ik_time_budget_s"] = o.ik_budget_s;
    p["table_height_m"] = std::isfinite(o.table_height_m) ? nlohmann::json(o.table_height_m) : nlohmann::json(nullptr);
    p["limit_margin_rad"] = o.limit_margin_rad;
    p["min_manipulability"] = o.min_manipulability;
  }
  p["fusion"] = fp.toJson();
  j["parameters"] = p;
  if (!o.out_ply.empty()) j["ply"] = o.out_ply;
  emitResult(j, o.out, g);
}

void registerNbv(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<NbvOptions>();
  auto* sub = app.add_subcommand("nbv", "Next best view by information gain over hemisphere candidates (thesis 4.3)");
  sub->add_option("--volume", o->volume, "Volume file written by fuse --out-volume (.pgv)")->required();
  sub->add_option("--bbox", o->bbox, "Target box x0,y0,z0,x1,y1,z1 in world [m]")->required();
  sub->add_option("--camera-pose", o->camera_pose,
                  "Current camera pose T_W_C file: 4x4 row-major, x y z qx qy qz qw, x y z rx ry rz, or YAML [m, rad]")
      ->required();
  sub->add_option("--gain", o->gain, "average-entropy | summed-entropy | rear-side | unknown-count")
      ->capture_default_str();
  sub->add_option("--out", o->out, "Write the JSON result here (default: stdout)");
  sub->add_option("--out-ply", o->out_ply,
                  "Write the candidate frusta as points coloured by utility (field sigma = utility scaled to [0, 1])");
  sub->add_option("--frustum-depth", o->frustum_depth_m, "Depth of the drawn frusta [m], in (0, 10]")
      ->capture_default_str()
      ->check(numberAbove(0, 10));
  sub->add_option("--explore-config", o->explore_config, "Explore parameters YAML (default: configs/explore/nbv.yaml)");
  sub->add_option("--intrinsics", o->intrinsics,
                  "Sensor intrinsics YAML: width height fx fy cx cy [px] (default: the config's D435 640x480)");
  sub->add_option("--theta", o->theta,
                  "Candidate polar angles from the vertical, comma separated [deg] (default 15,30)");
  sub->add_option("--phi-count", o->phi_count,
                  "Candidate azimuths per polar angle [1], in [1, 360] (default 8: every 45 deg)")
      ->check(CLI::Range(1, 360));
  sub->add_option("--radius", o->radius_m,
                  "Fixed candidate sphere radius [m], in (0, 100] (default: half the bbox diagonal + min range + 0.01)")
      ->check(numberAbove(0, 100));
  sub->add_option("--min-range", o->min_range_m,
                  "Camera minimum range for the radius rule [m], >= 0 (default 0.25, D435)")
      ->check(nonNegativeNumber());
  sub->add_option("--resolution-factor", o->resolution_factor,
                  "Ray image / sensor resolution [1], in (0, 1] (default 0.1)")
      ->check(numberAbove(0, 1));
  sub->add_option("--gamma", o->gamma, "Eq 69 cost weight [1], >= 0 (default 0.05)")->check(nonNegativeNumber());
  sub->add_option("--prior-variance", o->prior_variance,
                  "Entropy prior sigma0^2: posterior variance 1/(W + 1/sigma0^2), never-observed voxels sigma0^2 "
                  "[normalized t^2], > 0 (default 1)")
      ->check(positiveNumber());
  sub->add_option("--robot", o->robot, "Check reachability with this robot: panda | jaco7 | jaco6 | model.yaml");
  sub->add_option("--robot-base", o->robot_base, "Robot base in world: x,y,z[,qx,qy,qz,qw] [m] (default identity)");
  sub->add_option("--q", o->q,
                  "Current joint values, the IK seed, comma separated [rad] (default: the model's ready pose)");
  sub->add_option(
      "--hand-eye", o->hand_eye,
      "Flange -> camera transform file (handeye --out YAML or a pose file; default: the model's camera frame)");
  sub->add_option("--table-height", o->table_height_m,
                  "Table plane z in the robot base frame for the collision check [m] (default: none)");
  sub->add_option("--limit-margin", o->limit_margin_rad,
                  "Solutions closer than this to a joint limit are invalid [rad], in [0, pi]")
      ->capture_default_str()
      ->check(numberInRange(0, M_PI));
  sub->add_option("--min-manipulability", o->min_manipulability,
                  "Solutions below this manipulability (eq 84) are invalid [1], >= 0")
      ->capture_default_str()
      ->check(nonNegativeNumber());
  sub->add_option("--ik-time-budget-s", o->ik_budget_s, "IK CPU-time budget per candidate [s], in (0, 60]")
      ->check(numberAbove(0, 60))
      ->capture_default_str();
  addHiddenAlias(sub, "--ik-budget", "--ik-time-budget-s", o->ik_budget_s, numberAbove(0, 60));
  sub->callback([o, &g] { setAction([o, &g] { runNbv(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(nbv, registerNbv);

}  // namespace probgrasp::cli
