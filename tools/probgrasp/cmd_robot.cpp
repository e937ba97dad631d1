// `probgrasp robot info|fk|ik|collision-map`: kinematics utilities and the joint-space
// collision map (thesis 4.4-4.5.1). Parses flags, calls lib/robot, prints JSON.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "field_flags.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/collision_map_explain.hpp"
#include "probgrasp/robot/collision_map_robot.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::cli {
namespace {
using namespace probgrasp::robot;

struct RobotOptions {
  std::string robot = "panda", q, frame = "flange", out, target, seed_q, ik_mode = "speed", map, region_lower,
              region_upper;
  bool ik_cpu_time = false;
  double ik_budget_s = 0.005, step_deg = 7.5, margin_rad = 0.05, min_manip = 0.02, table_m = NAN;
  int leaf = 100, k = 500, queries = 1000, parts = 0;
};

// Library errors name parameter fields; these are the flags that set them.
const FieldFlags& robotFlags() {
  static const FieldFlags flags = {
      {"robot", "--robot"},
      {"frame", "--frame"},
      {"CollisionMapParams::frame", "--frame"},
      {"CollisionMapParams::step_rad", "--step-deg"},
      {"CollisionMapParams::region_lower_rad/region_upper_rad", "--region-lower/--region-upper"},
      {"CollisionMapParams::leaf_size", "--leaf-size"},
      {"IkParams::mode", "--ik-mode"},
      {"IkParams::time_budget_s", "--ik-time-budget-s"},
      {"samples", "--samples"}};
  return flags;
}

void robotAction(std::function<void()> f) {
  setAction([f = std::move(f)] { withFlagNames(robotFlags(), f); });
}

nlohmann::json poseJson(const RobotModel& m, const Eigen::VectorXd& q, int frame) {
  const ChainPoses P = forwardKinematics(m, q);
  const Eigen::Isometry3d& T = P.T_B_frame[static_cast<size_t>(frame)];
  const Eigen::MatrixXd J = jacobian(m, P, frame);
  nlohmann::json j;
  j["frame"] = m.frameName(frame);
  j["q_rad"] = std::vector<double>(q.data(), q.data() + q.size());
  j["position"] = {T.translation().x(), T.translation().y(), T.translation().z()};
  std::vector<double> R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(T.linear()(r, c));
  j["rotation"] = R;
  j["manipulability"] = manipulability(J);
  nlohmann::json jr = nlohmann::json::array();
  for (int r = 0; r < 6; ++r) {
    std::vector<double> row;
    for (int c = 0; c < J.cols(); ++c) row.push_back(J(r, c));
    jr.push_back(row);
  }
  j["jacobian"] = jr;
  j["joint_limit_distance_rad"] = jointLimitDistance(m, q);
  j["self_collision_distance_m"] = SelfCollisionChecker(m).check(P).min_distance_m;
  return j;
}

Eigen::VectorXd parseQ(const RobotModel& m, const std::string& s, const std::string& opt) {
  if (s.empty()) return m.ready;
  const auto v = parseNumberList(s, opt, static_cast<size_t>(m.dof()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

CollisionMapParams mapParams(const RobotOptions& o) {
  CollisionMapParams p;
  p.step_rad = o.step_deg * M_PI / 180.0;
  p.limit_margin_rad = o.margin_rad;
  p.min_manipulability = o.min_manip;
  p.frame = o.frame;
  p.table_height_m = o.table_m;
  p.leaf_size = o.leaf;
  p.index_parts = o.parts;
  if (!o.region_lower.empty()) p.region_lower_rad = parseNumberList(o.region_lower, "--region-lower", 6);
  if (!o.region_upper.empty()) p.region_upper_rad = parseNumberList(o.region_upper, "--region-upper", 6);
  return p;
}

void addCommon(CLI::App* c, RobotOptions& o) {
  c->add_option("--robot", o.robot, "panda | jaco7 | jaco6 | path/to/model.yaml (default panda)");
  c->add_option("--frame", o.frame, "flange | tool | camera | hand | link<i> (default flange)");
  c->add_option("--out", o.out, "Write the JSON result here (atomic) instead of stdout");
}

void registerRobot(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<RobotOptions>();
  auto* robot = app.add_subcommand("robot", "Robot kinematics, IK and the joint-space collision map (thesis 4.4-4.5)");
  robot->require_subcommand(1);

  auto* info = robot->add_subcommand("info", "Model summary: joints, limits, frames, capsules");
  addCommon(info, *o);
  info->callback([o, &g] {
    robotAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      nlohmann::json j = {{"command", "robot info"}, {"robot", m.name}, {"source", m.source}, {"dof", m.dof()}};
      for (const Joint& jt : m.joints)
        j["joints"].push_back({{"lower_rad", jt.lower_rad},
                               {"upper_rad", jt.upper_rad},
                               {"max_velocity_rad_s", jt.max_velocity_rad_s},
                               {"max_acceleration_rad_s2", jt.max_acceleration_rad_s2}});
      for (const auto& f : m.frames) j["frames"].push_back(f.name);
      j["capsules"] = m.capsules.size();
      j["collision_pairs"] = m.collision_pairs.size();
      j["ready_rad"] = std::vector<double>(m.ready.data(), m.ready.data() + m.ready.size());
      emitResult(j, o->out, g);
    });
  });

  auto* fk = robot->add_subcommand(
      "fk", "Forward kinematics: position [m], rotation (3x3 row-major), manipulability, Jacobian");
  addCommon(fk, *o);
  fk->add_option("--q", o->q, "Joint values q1,...,qn [rad] (default: the ready pose)");
  fk->callback([o, &g] {
    robotAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const Eigen::VectorXd q = parseQ(m, o->q, "--q");
      nlohmann::json j = poseJson(m, q, m.frameId(o->frame));
      j["command"] = "robot fk";
      j["robot"] = m.name;
      emitResult(j, o->out, g);
    });
  });

  auto* ik = robot->add_subcommand("ik", "Inverse kinematics (LMA + SLSQP) for the frame pose of --q (or --target)");
  addCommon(ik, *o);
  ik->add_option("--q", o->q, "Configuration whose frame pose is the target [rad] (default ready)");
  ik->add_option(
      "--target", o->target,
      "Target pose x,y,z [m],roll,pitch,yaw [rad], R = Rz(yaw) Ry(pitch) Rx(roll), in the base frame (overrides --q)");
  ik->add_option("--seed-q", o->seed_q, "IK seed configuration [rad] (default ready)");
  ik->add_option("--ik-mode", o->ik_mode, "speed | distance | manipulability (default speed)");
  ik->add_option("--ik-time-budget-s", o->ik_budget_s, "Time budget [s], in (0, 60] (default 0.005)")
      ->check(numberAbove(0, 60));
  ik->add_flag("--ik-cpu-time", o->ik_cpu_time, "Measure the budget in thread CPU time instead of wall-clock");
  ik->callback([o, &g] {
    robotAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const int frame = m.frameId(o->frame);
      Eigen::Isometry3d T;
      if (!o->target.empty()) {
        const auto v = parseNumberList(o->target, "--target", 6);
        T = rpyTransform({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
      } else {
        T = framePose(m, parseQ(m, o->q, "--q"), frame);
      }
      IkParams p;
      p.mode = parseIkMode(o->ik_mode);
      p.time_budget_s = o->ik_budget_s;
      p.cpu_time_budget = o->ik_cpu_time;
      p.frame_id = frame;
      p.seed = g.seed;
      const IkResult r = solveIk(m, T, parseQ(m, o->seed_q, "--seed-q"), p);
      nlohmann::json j = {{"command", "robot ik"},  {"robot", m.name},    {"ok", r.ok},
                          {"attempts", r.attempts}, {"solver", r.solver}, {"elapsed_s", r.elapsed_s}};
      if (r.ok) {
        j["solution"] = poseJson(m, r.q, frame);
        // The exact validity of the full solution (joint 7 included) at the default margins.
        const unsigned why = solutionInvalidityReasons(m, CollisionMapParams{}, r.q);
        j["solution"]["valid"] = why == 0;
        j["solution"]["invalidity_reasons"] = invalidityReasonName(why);
        j["position_error_m"] = r.position_error_m;
        j["rotation_error_rad"] = r.rotation_error_rad;
      }
      emitResult(j, o->out, g);
      if (!r.ok) throw DataError("robot ik: no solution within the time budget");
    });
  });

  auto* cm = robot->add_subcommand("collision-map", "Joint-space collision map (4.5.1, note 19)");
  cm->require_subcommand(1);
  auto addMap = [o](CLI::App* c) {
    addCommon(c, *o);
    c->add_option("--step-deg", o->step_deg, "Grid step [deg], in (0, 90] (default 7.5)")->check(numberAbove(0, 90));
    c->add_option("--limit-margin-rad", o->margin_rad, "Invalid within this of a joint limit [rad] (default 0.05)")
        ->check(numberInRange(0, M_PI));
    c->add_option("--min-manipulability", o->min_manip, "Invalid below this manipulability at --frame (default 0.02)")
        ->check(nonNegativeNumber());
    c->add_option("--table-height-m", o->table_m, "Optional table plane z [m] (default none)");
    c->add_option("--region-lower", o->region_lower,
                  "Restricted region lower bounds, 6 values [rad] (default joint limits)");
    c->add_option("--region-upper", o->region_upper,
                  "Restricted region upper bounds, 6 values [rad] (default joint limits)");
    c->add_option("--leaf-size", o->leaf, "KD-tree leaf size (default 100)")->check(CLI::PositiveNumber);
    c->add_option("--index-parts", o->parts, "KD-subtrees built in parallel (default 0: one per 25e6 cells)")
        ->check(CLI::NonNegativeNumber);
  };
  auto* build = cm->add_subcommand(
      "build", "Build the map file (--map FILE.pgcmap, its KD-tree beside it in FILE.pgcmap.kdtree) and print stats");
  addMap(build);
  build->add_option("--map", o->map, "Map file to write")->required();
  build->callback([o, &g] {
    robotAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      CollisionMapStats st;
      CollisionMap map = [&] {
        auto t = g.timer.scope("collision_map.build");
        return buildCollisionMap(m, mapParams(*o), &st);
      }();
      {
        auto t = g.timer.scope("collision_map.save");
        saveCollisionMap(map, o->map);
      }
      nlohmann::json j = st.toJson();
      j["command"] = "robot collision-map build";
      j["map"] = o->map;
      // Sizes and counts are integers in the JSON.
      j["file_bytes"] = std::uintmax_t{std::filesystem::file_size(o->map)};
      j["kdtree_file_bytes"] = std::filesystem::exists(o->map + ".kdtree")
                                   ? std::uintmax_t{std::filesystem::file_size(o->map + ".kdtree")}
                                   : std::uintmax_t{0};
      j["kdtree_bytes"] = static_cast<std::uint64_t>(map.indexBytes());
      emitResult(j, o->out, g);
    });
  });
  auto* query = cm->add_subcommand("query", "k nearest invalid configurations of --q");
  addCommon(query, *o);
  query->add_option("--map", o->map, "Map file")->required();
  query->add_option("--q", o->q, "Configuration [rad] (default ready)");
  query->add_option("--k", o->k, "Neighbours, in [1, 1e6] (default 500)")->check(CLI::Range(1, 1000000));
  query->callback([o, &g] {
    robotAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const CollisionMap map = loadCollisionMap(o->map);
      requireCollisionMapRobot(map, m, o->map);
      std::vector<std::uint32_t> idx;
      std::vector<float> d;
      map.knn(parseQ(m, o->q, "--q"), static_cast<size_t>(o->k), idx, d);
      nlohmann::json j = {{"command", "robot collision-map query"}, {"cells", map.size()}, {"k", idx.size()}};
      j["nearest_distance_rad"] = d.empty() ? nlohmann::json() : nlohmann::json(d[0]);
      if (!idx.empty()) {
        const Eigen::VectorXd c = map.configuration(idx[0]);
        j["nearest_q_rad"] = std::vector<double>(c.data(), c.data() + c.size());
      }
      emitResult(j, o->out, g);
    });
  });
  auto* explain = cm->add_subcommand(
      "explain",
      "Why the surface cells are invalid: exact count at joint-limit grid layers, reasons of --samples random cells");
  addCommon(explain, *o);
  explain->add_option("--map", o->map, "Map file")->required();
  explain->add_option("--samples", o->queries, "Surface cells sampled for the reason breakdown (default 1000)")
      ->check(CLI::PositiveNumber);
  explain->callback([o, &g] {
    robotAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const CollisionMap map = loadCollisionMap(o->map);
      requireCollisionMapRobot(map, m, o->map);
      nlohmann::json j = explainCollisionMap(m, map, o->queries, g.seed).toJson();
      j["command"] = "robot collision-map explain";
      j["map"] = o->map;
      emitResult(j, o->out, g);
    });
  });
}

}  // namespace
PROBGRASP_REGISTER_COMMAND(robot, registerRobot);
}  // namespace probgrasp::cli
