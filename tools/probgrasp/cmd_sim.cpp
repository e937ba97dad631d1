// `probgrasp sim --setup single|clutter --policy P --trials N [--seed S] [--shard i/n]
// --out trials.jsonl`: the closed loop of thesis 5.4 in simulation (lib/sim), one JSON
// line per trial. Trial i's scene seed is derived from (--seed, i), so a shard i/n (the
// trials [i N / n, (i + 1) N / n)) writes exactly the lines of one full run's block:
// shards concatenated in order give the same bytes as one run (with --no-wall-times;
// wall-clock fields differ between any two runs).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "fuse_options.hpp"
#include "grasp_options.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/io/directory_format.hpp"
#include "probgrasp/robot/collision_map_cache.hpp"
#include "probgrasp/robot/collision_map_robot.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/sim/config.hpp"
#include "probgrasp/sim/loop.hpp"
#include "probgrasp/sim/trial_figure.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct SimOptions {
  std::string setup, policy, out, shard = "0/1", sim_config, record, out_figure, arm_map = "cached";
  int trials = 0;
  bool no_wall_times = false;
  GraspCliOptions grasp;
};

std::pair<int, int> parseShard(const std::string& s) {
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t a = 0, b = 0;
    const int i = std::stoi(s.substr(0, slash), &a), n = std::stoi(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1 || n < 1 || i < 0 || i >= n) throw std::invalid_argument("range");
    return {i, n};
  } catch (const std::exception&) {
    throwUsageError("--shard", "expected i/n with 0 <= i < n, got '" + s + "'");
  }
}

void runSim(const SimOptions& o, GlobalOptions& g) {
  const sim::Setup setup = sim::parseSetup(o.setup, "--setup");
  const sim::Policy policy = sim::parsePolicy(o.policy, "--policy");
  if (o.trials < 1) throwUsageError("--trials", "must be at least 1");
  const auto [shard, shards] = parseShard(o.shard);
  const std::string cfg_path = o.sim_config.empty()
                                   ? (fs::path(configDir()) / "sim" / (sim::setupName(setup) + ".yaml")).string()
                                   : o.sim_config;
  if (!fs::exists(cfg_path)) throwDataError(cfg_path, "", "sim config file not found");
  const sim::SimConfig cfg = sim::loadSimConfig(cfg_path);

  // Fusion: Table 9's configs/fusion/simulation.yaml, then the sim config's fusion section.
  fusion::FusionParams fp;
  applyFusionYamlFile(fp, fs::path(configDir()) / "fusion" / "simulation.yaml");
  applyFusionYamlFile(fp, cfg_path);
  const auto noise_model = sensor::resolveNoiseModel(fp.sensor, configDir());

  GraspSetup gs;
  GraspCliOptions go = o.grasp;
  go.p_threshold = cfg.loop.p_threshold;
  resolveGraspSetup(go, g, gs);

  sim::TrialInputs in;
  in.loop = cfg.loop;
  in.fusion = fp;
  in.noise_model = noise_model.get();
  in.noise = synth::TabletopParams::defaultNoise();
  in.grasp.gripper = &gs.gripper;
  in.grasp.lut = &*gs.lut;
  in.grasp.params = gs.params;
  in.grasp.reach = gs.reachability();
  in.physics = cfg.physics;
  // With a robot the camera is the simulated arm's (lib/sim arm_motion.hpp) and a stop plans
  // the path to the pre-grasp; the controller's repulsion uses the collision map.
  std::optional<robot::CollisionMap> arm_map;
  if (gs.robot) {
    in.arm_robot = &*gs.robot;
    in.arm = cfg.arm;
    if (o.arm_map == "cached") {
      robot::CollisionMapParams mp;
      mp.step_rad = cfg.arm.collision_map_step_deg * M_PI / 180.0;
      arm_map = robot::loadOrBuildCollisionMap(*gs.robot, mp);
    } else if (o.arm_map != "none") {
      if (!fs::exists(o.arm_map)) throwDataError(o.arm_map, "", "collision map file not found (--arm-map)");
      arm_map = robot::loadCollisionMap(o.arm_map);
      robot::requireCollisionMapRobot(*arm_map, *gs.robot, o.arm_map);
    }
    in.arm_map = arm_map ? &*arm_map : nullptr;
  }
  in.nbv = sim::loadNbvConfig((fs::path(configDir()) / "explore" / "nbv.yaml").string());
  // The physics' finger coefficient and the planner's cone should be the same friction.
  const double physics_deg = std::atan(in.physics.fingerContactFriction()) * 180.0 / M_PI;
  if (std::abs(physics_deg - gs.lut->params().friction_angle_deg) > 0.1)
    spdlog::warn("sim: finger contact friction {:.3f} ({:.1f} deg) differs from the planner's {:.1f} deg cone",
                 in.physics.fingerContactFriction(), physics_deg, gs.lut->params().friction_angle_deg);

  const int begin = static_cast<int>(static_cast<long long>(o.trials) * shard / shards);
  const int end = static_cast<int>(static_cast<long long>(o.trials) * (shard + 1) / shards);
  std::string lines;
  Progress progress("sim " + o.policy, static_cast<size_t>(end - begin));
  for (int i = begin; i < end; ++i) {
    const std::uint64_t scene_seed = deriveSeed(g.seed, static_cast<std::uint64_t>(i));
    const auto t0 = std::chrono::steady_clock::now();
    const sim::SimScene scene = sim::makeSimScene(setup, scene_seed, cfg.scene, cfg.start);
    const double scene_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const sim::TrialResult r = sim::runTrial(scene, policy, in, scene_seed, !o.record.empty());
    nlohmann::json j;
    j["trial"] = i;
    j["setup"] = sim::setupName(setup);
    j["policy"] = o.policy;
    j["seed"] = g.seed;
    j["scene_seed"] = scene_seed;
    j["scene"] = sim::toJson(scene);
    j["target_kind"] = scene.targetObject().kind;
    const nlohmann::json result = sim::toJson(r, !o.no_wall_times);
    for (auto it = result.begin(); it != result.end(); ++it) j[it.key()] = it.value();
    if (!o.no_wall_times) j["wall"]["scene_s"] = scene_s;
    lines += j.dump() + "\n";
    if (!o.record.empty()) {
      SequenceMetadata meta;
      meta.kind = "dir";
      meta.name = "sim " + sim::setupName(setup) + " trial " + std::to_string(i);
      meta.sensor = fp.sensor;
      InMemorySequence seq(meta, in.loop.intrinsics(), r.frames);
      const fs::path dir = fs::path(o.record) / ("trial_" + std::to_string(i));
      io::writeDirectoryDataset(seq, dir, true);
      const auto b = scene.targetObject().worldBounds();
      writeFileAtomically(
          dir / "bbox.json",
          nlohmann::json({{"bbox_m", {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()}}})
                  .dump(2) +
              "\n");
    }
    if (!o.out_figure.empty()) {
      fs::create_directories(o.out_figure);
      sim::writeTrialFigure(fs::path(o.out_figure) / ("trial_" + std::to_string(i) + ".ply"), scene, r,
                            in.loop.intrinsics());
    }
    spdlog::info("sim trial {}: {} after {} views ({:.1f} s simulated)", i, r.outcome, r.views, r.st_sim_s);
    progress.advance();
  }
  progress.finish();
  if (o.out.empty() || o.out == "-") {
    std::cout << lines << std::flush;
  } else {
    writeFileAtomically(o.out, lines);
  }
}

void registerSim(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* sub = app.add_subcommand(
      "sim",
      "Closed-loop grasping in simulation (thesis 5.4, Table 10): one JSON line per trial; see lib/sim/README.md");
  sub->add_option("--setup", o->setup, "single (one YCB object) | clutter (four boxes / cylinders)")->required();
  sub->add_option("--policy", o->policy,
                  "initial-view | circular | forced-N (circular, no stop before N views) | ours (next best view, "
                  "average entropy) | ours-se (summed entropy) | ours-rs (rear side) | ours-unknown (unknown "
                  "voxels) | antipodal-energy | cluster (ours' views with that evaluator)")
      ->required();
  sub->add_option("--trials", o->trials,
                  "Number of trials N [1], in [1, 1e6] (scene seeds derived from --seed and the index)")
      ->required()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--shard", o->shard, "Run only block i of n of the trials: i/n")->capture_default_str();
  sub->add_option("--out", o->out, "Trial lines (JSONL), written atomically; - or empty = stdout");
  sub->add_option("--sim-config", o->sim_config, "Sim config YAML (default configs/sim/<setup>.yaml)");
  sub->add_option("--record", o->record,
                  "Write each trial's fused frames, camera poses and target bbox as a dir: dataset DIR/trial_<i>");
  sub->add_option("--out-figure", o->out_figure,
                  "Write each trial's Fig 36 as DIR/trial_<i>.ply: camera path, a frustum every 10 policy steps, the "
                  "chosen grasp, the target (eval/plots/sim_fig36.py draws it)");
  sub->add_flag("--no-wall-times", o->no_wall_times,
                "Leave out the wall-clock fields (the lines are then the same bytes for the same seed)");
  sub->add_option("--fc-lut", o->grasp.fc_lut, "Force-closure table file (default: the cached default table)");
  sub->add_option("--max-pairs", o->grasp.max_pairs, "Pose resolutions tried at most per policy step [1]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--angle-step", o->grasp.angle_step_deg, "Approach angle step on the half circle [deg]")
      ->check(CLI::Range(0.1, 180.0))
      ->capture_default_str();
  sub->add_option("--robot", o->grasp.robot,
                  "Simulate this robot (panda | model.yaml): the camera on its arm under the null-space controller "
                  "at the control rate, grasp reachability (IK) and the path to the pre-grasp (outcome no-path); "
                  "default: none (a kinematic camera)");
  sub->add_option("--arm-map", o->arm_map,
                  "With --robot: the arm controller's joint-space collision map: cached (the cached map at the "
                  "config's arm.collision_map_step_deg [deg], built once) | none (no repulsion) | FILE")
      ->capture_default_str();
  sub->callback([o, &g] { setAction([o, &g] { runSim(*o, g); }); });
}

}  // namespace
PROBGRASP_REGISTER_COMMAND(sim, registerSim);
}  // namespace probgrasp::cli
