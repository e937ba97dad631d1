// `probgrasp replay SPEC --bbox x0,y0,z0,x1,y1,z1 --out T.json` (CLI.md): replays a
// recorded or converted sequence as an online policy would see it. Policy ticks run at
// --rate Hz of sequence time from the first frame's timestamp; at each tick the latest
// frame that arrived since the previous tick is fused (frames in between are skipped, as a
// policy busy with its previous step would miss them; --integrate all fuses them all),
// then grasps are planned on the volume (grasp::planGrasps). The timeline says, per tick,
// what the method knew: best P_fc, candidates, whether a grasp above P_thr exists, and the
// stage timings; the summary says when a grasp first became available.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "fuse_options.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct ReplayOptions {
  std::string spec, bbox, out, integrate = "latest";
  double rate_hz = 5.0;
  FusionCliOptions fusion;
  // Grasp options: the names and defaults of `probgrasp grasp`.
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
};

Eigen::AlignedBox3d parseBbox(const std::string& text) {
  const auto b = parseNumberList(text, "--bbox", 6);
  for (double v : b)
    if (!std::isfinite(v)) throwUsageError("--bbox", "every corner coordinate must be finite");
  const Eigen::Vector3d lo(b[0], b[1], b[2]), hi(b[3], b[4], b[5]);
  if ((hi.array() <= lo.array()).any()) throwUsageError("--bbox", "x1,y1,z1 must exceed x0,y0,z0 (empty box)");
  return Eigen::AlignedBox3d(lo, hi);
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

double stageTotal(const StageTimer& t, const std::string& stage) {
  double sum = 0;
  for (double v : t.samples(stage)) sum += v;
  return sum;
}

nlohmann::json boxJson(const Eigen::AlignedBox3d& b) {
  return {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()};
}

void runReplay(const ReplayOptions& o, GlobalOptions& g) {
  if (!(o.rate_hz > 0) || !std::isfinite(o.rate_hz)) throwUsageError("--rate", "must be a positive number of Hz");
  if (o.integrate != "latest" && o.integrate != "all") throwUsageError("--integrate", "expected latest | all");
  const bool fuse_all = o.integrate == "all";
  const Eigen::AlignedBox3d box = parseBbox(o.bbox);

  // Grasp parameters exactly as `grasp` sets them.
  grasp::GraspParams gp;
  gp.evaluator = grasp::parseEvaluator(o.evaluator);
  gp.max_grasps = o.top;
  gp.max_pairs_resolved = o.max_pairs;
  gp.pairs.p_threshold = o.p_threshold;
  gp.poses.angle_step_rad = o.angle_step_deg * M_PI / 180.0;
  gp.poses.open_to_max = !o.open_to_width;
  gp.poses.opening_margin_m = o.opening_margin_m;
  const grasp::GripperModel gripper = grasp::loadGripperByName(o.gripper, configDir());
  gp.pairs.max_width_m = o.max_width_m ? std::min(*o.max_width_m, gripper.max_opening_m) : gripper.max_opening_m;
  gp.cluster.contact_length_m = gripper.finger_contact_length_m;
  gp.cluster.pad_width_m = gripper.finger_pad_width_m;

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

  // The sequence and the fusion parameters (`fuse`'s resolution). Without --bounds or a
  // config box, a dataset that suggests a workspace (synth:tabletop: the Table 9 cube)
  // gets it; otherwise the bounds come from every frame's frustum (autoBounds), which
  // looks ahead in the recording but does not change what is fused when.
  const io::DatasetSpec spec = io::parseDatasetSpec(o.spec);
  std::unique_ptr<Sequence> seq = io::openDataset(spec);
  if (seq->size() == 0) throwDataError(o.spec, "frames", "the sequence has no frames");
  fusion::FusionParams fp = resolveFusionParams(spec, *seq, o.fusion, g);
  std::string bounds_source = fp.bounds ? (o.fusion.bounds.empty() ? "config" : "--bounds") : "";
  if (!fp.bounds && o.fusion.bounds != "auto") {
    const auto& extra = seq->metadata().extra;
    if (auto it = extra.find("workspace_bounds_m"); it != extra.end()) {
      const auto b = parseNumberList(it->second, "workspace_bounds_m", 6);
      fp.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(b[0], b[1], b[2]), Eigen::Vector3d(b[3], b[4], b[5]));
      bounds_source = "dataset workspace_bounds_m";
    }
  }
  const auto noise = sensor::resolveNoiseModel(fp.sensor, configDir());
  if (!fp.bounds) {
    StageTimer::Scope s(&g.timer, "auto_bounds");
    fp.bounds = fusion::autoBounds(*seq, fp);
    bounds_source = "auto";
  }
  if (!box.intersects(*fp.bounds)) throwUsageError("--bbox", "the box does not overlap the fusion bounds");
  std::unique_ptr<fusion::Integrator> integrator = fusion::makeIntegrator(fp, *noise);

  std::optional<stats::FcLut> lut;
  {
    StageTimer::Scope s(&g.timer, "fc_lut");
    lut.emplace(grasp::loadOrBuildFcLut(o.fc_lut));
  }
  gp.pairs.friction_angle_rad = lut->params().friction_angle_deg * M_PI / 180.0;

  // The policy loop. Frames are read once, in order; `pending` holds the frames that
  // arrived since the last tick (only the newest is kept unless --integrate all).
  const Intrinsics& k = seq->intrinsics();
  const size_t n = seq->size();
  std::vector<DepthFrame> pending;
  size_t next = 0, fused = 0, skipped = 0;
  std::optional<DepthFrame> lookahead;
  auto peek = [&]() -> const DepthFrame& {
    if (!lookahead) {
      StageTimer::Scope s(&g.timer, "load");
      lookahead = seq->frame(next);
    }
    return *lookahead;
  };
  const double t0 = peek().timestamp_s;
  double last_t = t0;
  nlohmann::json steps = nlohmann::json::array();
  nlohmann::json previous_eval;
  std::optional<size_t> first_step;
  double first_time = 0;
  size_t first_frames = 0;
  int last_frame_index = -1;
  double last_frame_time = 0;
  constexpr double kEps = 1e-9;
  for (size_t step = 0; next < n || !pending.empty(); ++step) {
    const double tick = t0 + static_cast<double>(step) / o.rate_hz;
    while (next < n && peek().timestamp_s <= tick + kEps) {
      DepthFrame f = std::move(*lookahead);
      lookahead.reset();
      if (!(f.timestamp_s >= last_t - kEps))
        throwDataError(f.source, "timestamp_s", "timestamps must not decrease (frame " + std::to_string(next) + ")");
      last_t = f.timestamp_s;
      ++next;
      if (!fuse_all && !pending.empty()) {
        ++skipped;
        pending.clear();
      }
      pending.push_back(std::move(f));
    }
    nlohmann::json s;
    s["step"] = step;
    s["time_s"] = tick - t0;
    nlohmann::json integrated = nlohmann::json::array();
    double integrate_ms = 0;
    for (const DepthFrame& f : pending) {
      const auto a = std::chrono::steady_clock::now();
      integrator->integrate(f, k);
      integrate_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
      integrated.push_back(f.index);
      last_frame_index = f.index;
      last_frame_time = f.timestamp_s - t0;
      ++fused;
    }
    const bool new_data = !pending.empty();
    pending.clear();
    g.timer.record("integrate", integrate_ms);
    s["frame_index"] = last_frame_index;
    s["frame_time_s"] = last_frame_time;
    s["frames_integrated"] = integrated;
    s["frames_fused"] = fused;
    s["frames_skipped"] = skipped;
    nlohmann::json timing = {{"integrate", integrate_ms}, {"contacts", 0.0}, {"pairs", 0.0}, {"poses", 0.0}, {"ik", 0.0}};
    if (new_data) {
      StageTimer st;
      const grasp::GraspResult r =
          grasp::planGrasps(integrator->volume(), integrator->params(), box, gripper, *lut, gp, reach ? &*reach : nullptr, &st);
      for (const char* stage : {"contacts", "pairs", "poses", "ik"}) {
        timing[stage] = stageTotal(st, stage);
        g.timer.record(stage, stageTotal(st, stage));
      }
      const bool available = !r.grasps.empty() && r.grasps.front().feasible;
      previous_eval = {{"best_p_fc", r.best_p_fc},
                       {"contacts", r.contacts.kept},
                       {"candidates",
                        {{"pairs", r.pairs},
                         {"pairs_resolved", r.pairs_resolved},
                         {"collision_free", r.collision_free},
                         {"reachable", r.reachable},
                         {"grasps", r.grasps.size()}}},
                       {"grasp_available", available},
                       {"top_grasp", r.grasps.empty() ? nlohmann::json(nullptr) : grasp::toJson(r.grasps.front())}};
      if (available && !first_step) {
        first_step = step;
        first_time = tick - t0;
        first_frames = fused;
      }
    }
    // A tick without a new frame leaves the volume unchanged: the previous evaluation holds.
    s["evaluated"] = new_data;
    for (auto it = previous_eval.begin(); it != previous_eval.end(); ++it) s[it.key()] = it.value();
    s["timing_ms"] = timing;
    steps.push_back(std::move(s));
  }

  nlohmann::json j;
  j["command"] = "replay";
  j["dataset"] = spec.canonical();
  j["bbox_m"] = boxJson(box);
  j["rate_hz"] = o.rate_hz;
  j["integrate"] = o.integrate;
  j["variant"] = fusion::variantName(fp.variant);
  j["fusion_bounds_m"] = boxJson(*fp.bounds);
  j["fusion_bounds_source"] = bounds_source;
  j["evaluator"] = grasp::evaluatorName(gp.evaluator);
  j["gripper"] = gripper.name;
  j["robot"] = robot ? nlohmann::json(robot->name) : nlohmann::json(nullptr);
  nlohmann::json params = gp.toJson();
  params["fusion"] = integrator->params().toJson();
  params["noise_model"] = {{"name", noise->name()}, {"parameters", noise->parameters()}};
  params["fc_lut"] = o.fc_lut.empty() ? nlohmann::json("cache") : nlohmann::json(o.fc_lut);
  if (reach) {
    params["robot_base"] = toJson(reach->T_W_base);
    params["ik_time_budget_s"] = o.ik_budget_s;
    params["collision_map"] = o.collision_map;
    params["map_min_distance_rad"] = o.map_min_distance_rad;
  }
  j["parameters"] = params;
  j["steps"] = steps;
  j["summary"] = {{"steps", steps.size()},
                  {"sequence_frames", n},
                  {"frames_fused", fused},
                  {"frames_skipped", skipped},
                  {"sequence_duration_s", last_t - t0},
                  {"grasp_available", first_step.has_value()},
                  {"first_grasp_step", first_step ? nlohmann::json(*first_step) : nlohmann::json(nullptr)},
                  {"first_grasp_time_s", first_step ? nlohmann::json(first_time) : nlohmann::json(nullptr)},
                  {"first_grasp_frames_fused", first_step ? nlohmann::json(first_frames) : nlohmann::json(nullptr)},
                  {"final_best_p_fc", previous_eval.value("best_p_fc", 0.0)}};
  emitResult(j, o.out, g);
}

void registerReplay(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<ReplayOptions>();
  auto* sub = app.add_subcommand(
      "replay", "Replay a sequence at a policy rate, fusing (proposed variant) and planning grasps after each step");
  sub->add_option("spec", o->spec, "Dataset spec KIND:PATH[?k=v...] (robi:, dir:, bag:, synth:)")->required();
  sub->add_option("--bbox", o->bbox, "Target box x0,y0,z0,x1,y1,z1 in world [m]")->required();
  sub->add_option("--out", o->out, "Write the JSON timeline here (default: stdout)");
  sub->add_option("--rate", o->rate_hz, "Policy rate [Hz of sequence time]")->capture_default_str();
  sub->add_option("--integrate", o->integrate,
                  "latest: fuse the newest frame at each tick, skip the rest | all: fuse every frame")
      ->capture_default_str();
  addFusionOptions(sub, o->fusion, true);
  sub->add_option("--evaluator", o->evaluator, "probabilistic | antipodal-energy | cluster")->capture_default_str();
  sub->add_option("--top", o->top, "Number of grasps planned per step, K [1]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--p-threshold", o->p_threshold, "Force-closure probability threshold P_thr (eq 107) [1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--gripper", o->gripper, "configs/grippers/NAME.yaml or a path to a gripper YAML")->capture_default_str();
  sub->add_option("--max-width", o->max_width_m, "Widest contact pair [m] (default: the gripper's maximum opening)");
  sub->add_option("--max-pairs", o->max_pairs, "Pose resolutions tried at most per step [1]")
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
  sub->callback([o, &g] { setAction([o, &g] { runReplay(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(replay, registerReplay);

}  // namespace probgrasp::cli
