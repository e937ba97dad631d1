// `probgrasp control fig41`: the controller comparison of thesis Fig 41-43 (eq 89 vs
// eq 90). Uses --map FILE, or the thesis's 7.5 deg map from the collision-map cache
// (built once, minutes and GBs; --map-step-deg 15 for a quick coarse one).
#include <cmath>
#include <memory>

#include "cli_common.hpp"
#include "field_flags.hpp"
#include "probgrasp/control/fig41.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/collision_map_cache.hpp"
#include "probgrasp/robot/collision_map_robot.hpp"

namespace probgrasp::cli {
namespace {

struct ControlOptions {
  std::string robot = "panda", map, out, csv_dir, alphas = "0,0.02,0.04,0.06,0.08,0.1,0.12,0.14,0.16,0.18,0.2";
  std::string target = "0.35,0.30,0.10", goal = "-0.15,0.35,0.45";
  double beta = 10, d_thr = 0.3, dt = 0.001, map_step_deg = 7.5, max_time = 30, speed = 0.05;
  int k = 500;
  int knn_cache = 2000;
};

void runFig41Command(const ControlOptions& o, GlobalOptions& g) {
  const robot::RobotModel m = robot::loadRobot(o.robot, configDir());
  robot::CollisionMap map;
  nlohmann::json map_info;
  if (!o.map.empty()) {
    auto t = g.timer.scope("control.load_map");
    map = robot::loadCollisionMap(o.map);
    robot::requireCollisionMapRobot(map, m, o.map);
    map_info = {{"file", o.map}};
  } else {
    auto t = g.timer.scope("control.cached_map");
    robot::CollisionMapParams mp;
    mp.step_rad = o.map_step_deg * M_PI / 180.0;
    robot::CachedMapInfo cached;
    map = robot::loadOrBuildCollisionMap(m, mp, &cached);
    map_info = cached.built ? cached.stats.toJson() : nlohmann::json::object();
    map_info["file"] = cached.path;
    map_info["from_cache"] = !cached.built;
    map_info["step_deg"] = o.map_step_deg;
  }
  control::Fig41Params p;
  p.alphas = parseNumberList(o.alphas, "--alphas");
  p.beta = o.beta;
  p.d_thr_rad = o.d_thr;
  p.k = static_cast<size_t>(o.k);
  p.knn_cache = static_cast<size_t>(o.knn_cache);
  p.dt_s = o.dt;
  p.linear_speed_m_s = o.speed;
  p.sim.max_time_s = o.max_time;
  const auto tv = parseNumberList(o.target, "--target", 3), gv = parseNumberList(o.goal, "--goal", 3);
  p.scan_target = Eigen::Vector3d(tv[0], tv[1], tv[2]);
  p.goal_position = Eigen::Vector3d(gv[0], gv[1], gv[2]);
  p.csv_dir = o.csv_dir;
  nlohmann::json j;
  {
    auto t = g.timer.scope("control.fig41");
    j = control::runFig41(m, map, p);
  }
  j["command"] = "control fig41";
  j["map"] = map_info;
  emitResult(j, o.out, g);
}

void registerControl(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<ControlOptions>();
  auto* control = app.add_subcommand("control", "Null-space repulsive controller (thesis 4.5, eq 81-90)");
  control->require_subcommand(1);
  auto* f = control->add_subcommand(
      "fig41", "Fig 41: both laws for alpha 0..0.2, beta 10, from ready to a goal across self-collision");
  f->add_option("--robot", o->robot, "Robot (default panda)");
  f->add_option("--map", o->map,
                "Collision map file (robot collision-map build); default: the cached map at --map-step-deg");
  f->add_option(
       "--map-step-deg", o->map_step_deg,
       "Grid step [deg], in (0, 90], of the cached map used when --map is absent (default 7.5, the thesis's; built "
       "once into "
       "$PROBGRASP_CACHE_DIR/collision_map, ~3 min, 5.5 GB peak, 3.6 GB on disk; 15: a coarse map in seconds, on "
       "which the proposed law stops at a joint limit)")
      ->check(numberAbove(0, 90));
  f->add_option("--alphas", o->alphas, "Comma list of alpha values (default 0,0.02,...,0.2)");
  f->add_option("--beta", o->beta, "Null-space weight beta [1] (default 10)")->check(nonNegativeNumber());
  f->add_option("--d-thr-rad", o->d_thr, "Activation threshold d_thr [rad] (default 0.3)")->check(positiveNumber());
  f->add_option("--k", o->k, "Neighbours per query, in [1, 1e6] (default 500)")->check(CLI::Range(1, 1000000));
  f->add_option("--knn-cache", o->knn_cache,
                "Neighbours cached between steps, exact by the triangle inequality (default 2000; 0: query the KD-tree "
                "every step)")
      ->check(CLI::NonNegativeNumber);
  f->add_option("--dt-s", o->dt, "Control period [s], in (0, 1] (default 0.001)")->check(numberAbove(0, 1));
  f->add_option("--speed-m-s", o->speed, "Desired linear speed l_vd [m/s], in (0, 10] (default 0.05)")
      ->check(numberAbove(0, 10));
  f->add_option("--max-time-s", o->max_time, "Simulated time limit per run [s], in (0, 3600] (default 30)")
      ->check(numberAbove(0, 3600));
  f->add_option("--target", o->target, "Scan target x,y,z [m] (default 0.35,0.30,0.10)");
  f->add_option("--goal", o->goal, "Camera goal position x,y,z [m] (default -0.15,0.35,0.45)");
  f->add_option("--csv-dir", o->csv_dir, "Write per-run trajectories / joint velocities as CSV here");
  f->add_option("--out", o->out, "Write the JSON result here (atomic) instead of stdout");
  f->callback([o, &g] {
    setAction([o, &g] {
      const FieldFlags flags = {{"robot", "--robot"},
                                {"CollisionMapParams::step_rad", "--map-step-deg"},
                                {"ControllerParams::d_thr_rad", "--d-thr-rad"},
                                {"ControllerParams::dt_s", "--dt-s"},
                                {"ControllerParams::alpha/beta", "--alphas/--beta"},
                                {"CollisionMapParams::leaf_size", "--map (its leaf_size)"}};
      withFlagNames(flags, [&] { runFig41Command(*o, g); });
    });
  });
}

}  // namespace
PROBGRASP_REGISTER_COMMAND(control, registerControl);
}  // namespace probgrasp::cli
