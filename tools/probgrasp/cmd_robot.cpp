// `probgrasp robot info|fk|ik|collision-map`: kinematics utilities and the joint-space
// collision map (thesis 4.4-4.5.1). Parses flags, calls lib/robot, prints JSON.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"

namespace probgrasp::cli {
namespace {
using namespace probgrasp::robot;

struct RobotOptions {
  std::string robot = "panda", q, frame = "flange", out, target, seed_q, ik_mode = "speed", map, region_lower, region_upper;
  bool ik_cpu_time = false;
  double ik_budget_s = 0.005, step_deg = 7.5, margin_rad = 0.05, min_manip = 0.02, table_m = NAN;
  int leaf = 100, k = 500, queries = 1000, parts = 0;
  std::string leaves = "10,20,50,100,200,500,1000";
};

// This thread's CPU time [ms]: query timings that a loaded machine's preemption does not inflate.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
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
    setAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      nlohmann::json j = {{"command", "robot info"}, {"robot", m.name}, {"source", m.source}, {"dof", m.dof()}};
      for (const Joint& jt : m.joints)
        j["joints"].push_back({{"lower_rad", jt.lower_rad}, {"upper_rad", jt.upper_rad}, {"max_velocity_rad_s", jt.max_velocity_rad_s},
                               {"max_acceleration_rad_s2", jt.max_acceleration_rad_s2}});
      for (const auto& f : m.frames) j["frames"].push_back(f.name);
      j["capsules"] = m.capsules.size();
      j["collision_pairs"] = m.collision_pairs.size();
      j["ready_rad"] = std::vector<double>(m.ready.data(), m.ready.data() + m.ready.size());
      emitResult(j, o->out, g);
    });
  });

  auto* fk = robot->add_subcommand("fk", "Forward kinematics: position [m], rotation (3x3 row-major), manipulability, Jacobian");
  addCommon(fk, *o);
  fk->add_option("--q", o->q, "Joint values q1,...,qn [rad] (default: the ready pose)");
  fk->callback([o, &g] {
    setAction([o, &g] {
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
  ik->add_option("--target", o->target, "Target pose x,y,z [m],roll,pitch,yaw [rad] (overrides --q)");
  ik->add_option("--seed-q", o->seed_q, "IK seed configuration [rad] (default ready)");
  ik->add_option("--ik-mode", o->ik_mode, "speed | distance | manipulability (default speed)");
  ik->add_option("--ik-time-budget-s", o->ik_budget_s, "Time budget [s] (default 0.005)")->check(CLI::PositiveNumber);
  ik->add_flag("--ik-cpu-time", o->ik_cpu_time, "Measure the budget in thread CPU time instead of wall-clock");
  ik->callback([o, &g] {
    setAction([o, &g] {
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
      nlohmann::json j = {{"command", "robot ik"}, {"robot", m.name}, {"ok", r.ok}, {"attempts", r.attempts},
                          {"solver", r.solver}, {"elapsed_s", r.elapsed_s}};
      if (r.ok) {
        j["solution"] = poseJson(m, r.q, frame);
        j["position_error_m"] = r.position_error_m;
        j["rotation_error_rad"] = r.rotation_error_rad;
      }
      emitResult(j, o->out, g);
      if (!r.ok) throw DataError("robot ik: no solution within the time budget");
    });
  });

  auto* ikb = robot->add_subcommand("ik-bench", "IK on --poses random reachable poses (FK of uniform random configurations), from the ready seed: success rate and time distribution");
  addCommon(ikb, *o);
  ikb->add_option("--poses", o->queries, "Number of poses (default 1000)")->check(CLI::PositiveNumber);
  ikb->add_option("--ik-mode", o->ik_mode, "speed | distance | manipulability (default speed)");
  ikb->add_option("--ik-time-budget-s", o->ik_budget_s, "Time budget [s] (default 0.005)")->check(CLI::PositiveNumber);
  ikb->add_flag("--ik-cpu-time", o->ik_cpu_time, "Measure the budget in thread CPU time (benchmarking on a loaded machine)");
  ikb->callback([o, &g] {
    setAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const int frame = m.frameId(o->frame);
      IkParams p;
      p.mode = parseIkMode(o->ik_mode);
      p.time_budget_s = o->ik_budget_s;
      p.cpu_time_budget = o->ik_cpu_time;
      p.frame_id = frame;
      Rng rng = makeRng(g.seed, 6);
      std::vector<double> ms_all, ms_ok;
      std::vector<int> attempts;
      int ok = 0, sqp_wins = 0;
      for (int t = 0; t < o->queries; ++t) {
        const Eigen::Isometry3d T = framePose(m, randomConfiguration(m, rng), frame);
        p.seed = g.seed * 1000003ULL + static_cast<std::uint64_t>(t);
        const IkResult r = solveIk(m, T, m.ready, p);
        ms_all.push_back(1e3 * r.elapsed_s);
        attempts.push_back(r.attempts);
        if (r.ok) {
          ++ok;
          ms_ok.push_back(1e3 * r.elapsed_s);
          sqp_wins += r.solver == "slsqp";
        }
      }
      auto quant = [](std::vector<double> v) {
        nlohmann::json j;
        if (v.empty()) return j;
        std::sort(v.begin(), v.end());
        for (double f : {0.5, 0.9, 0.99}) j[fmt::format("p{}", static_cast<int>(f * 100))] = v[static_cast<size_t>(f * (v.size() - 1))];
        j["max"] = v.back();
        return j;
      };
      std::vector<double> att(attempts.begin(), attempts.end());
      emitResult({{"command", "robot ik-bench"}, {"robot", m.name}, {"frame", m.frameName(frame)}, {"poses", o->queries},
                  {"valid", ok}, {"success_rate", static_cast<double>(ok) / o->queries}, {"time_budget_s", p.time_budget_s},
                  {"budget_clock", p.cpu_time_budget ? "thread_cpu" : "wall"}, {"wall_ms_all", quant(ms_all)},
                  {"wall_ms_valid", quant(ms_ok)}, {"attempts", quant(att)}, {"slsqp_solutions", sqp_wins}},
                 o->out, g);
    });
  });

  auto* cm = robot->add_subcommand("collision-map", "Joint-space collision map (4.5.1, note 19)");
  cm->require_subcommand(1);
  auto addMap = [o](CLI::App* c) {
    addCommon(c, *o);
    c->add_option("--step-deg", o->step_deg, "Grid step [deg] (default 7.5)")->check(CLI::PositiveNumber);
    c->add_option("--limit-margin-rad", o->margin_rad, "Invalid within this of a joint limit [rad] (default 0.05)");
    c->add_option("--min-manipulability", o->min_manip, "Invalid below this manipulability at --frame (default 0.02)");
    c->add_option("--table-height-m", o->table_m, "Optional table plane z [m] (default none)");
    c->add_option("--region-lower", o->region_lower, "Restricted region lower bounds, 6 values [rad] (default joint limits)");
    c->add_option("--region-upper", o->region_upper, "Restricted region upper bounds, 6 values [rad] (default joint limits)");
    c->add_option("--leaf-size", o->leaf, "KD-tree leaf size (default 100)")->check(CLI::PositiveNumber);
    c->add_option("--index-parts", o->parts, "KD-subtrees built in parallel (default 0: one per 25e6 cells)")->check(CLI::NonNegativeNumber);
  };
  auto* build = cm->add_subcommand("build", "Build the map file (--out FILE.pgcmap) and print stats");
  addMap(build);
  build->add_option("--map", o->map, "Map file to write")->required();
  build->callback([o, &g] {
    setAction([o, &g] {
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
      j["file_bytes"] = static_cast<double>(std::filesystem::file_size(o->map));
      j["kdtree_file_bytes"] = std::filesystem::exists(o->map + ".kdtree") ? static_cast<double>(std::filesystem::file_size(o->map + ".kdtree")) : 0.0;
      j["kdtree_bytes"] = map.indexBytes();
      emitResult(j, o->out, g);
    });
  });
  auto* query = cm->add_subcommand("query", "k nearest invalid configurations of --q");
  addCommon(query, *o);
  query->add_option("--map", o->map, "Map file")->required();
  query->add_option("--q", o->q, "Configuration [rad] (default ready)");
  query->add_option("--k", o->k, "Neighbours (default 500)")->check(CLI::PositiveNumber);
  query->callback([o, &g] {
    setAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const CollisionMap map = loadCollisionMap(o->map);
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
  auto* explain = cm->add_subcommand("explain", "Why the surface cells are invalid: exact count at joint-limit grid layers, reasons of --samples random cells");
  addCommon(explain, *o);
  explain->add_option("--map", o->map, "Map file")->required();
  explain->add_option("--samples", o->queries, "Surface cells sampled for the reason breakdown (default 1000)")->check(CLI::PositiveNumber);
  explain->callback([o, &g] {
    setAction([o, &g] {
      const RobotModel m = loadRobot(o->robot, configDir());
      const CollisionMap map = loadCollisionMap(o->map);
      const CollisionMapParams p = collisionMapParamsOf(map);
      const GridSpec& grid = map.grid();
      // Grid values within the margin of a limit, per joint: the cells on such a layer are
      // invalid whatever the arm's geometry.
      std::array<std::vector<char>, kMapDims> at_limit;
      nlohmann::json layers = nlohmann::json::array();
      for (int j = 0; j < kMapDims; ++j) {
        const auto ju = static_cast<size_t>(j);
        at_limit[ju].resize(static_cast<size_t>(grid.counts[ju]));
        std::vector<int> which;
        for (int i = 0; i < grid.counts[ju]; ++i) {
          const double v = grid.lower[ju] + i * grid.step;
          at_limit[ju][static_cast<size_t>(i)] = v - m.joints[j].lower_rad < p.limit_margin_rad || m.joints[j].upper_rad - v < p.limit_margin_rad;
          if (at_limit[ju][static_cast<size_t>(i)]) which.push_back(i);
        }
        layers.push_back(which);
      }
      std::array<double, kMapDims> per_joint{};
      double on_layer = 0;
      for (size_t c = 0; c < map.size(); ++c) {
        bool any = false;
        for (int j = 0; j < kMapDims; ++j)
          if (at_limit[static_cast<size_t>(j)][static_cast<size_t>(map.cell(c)[j])]) {
            per_joint[static_cast<size_t>(j)] += 1;
            any = true;
          }
        on_layer += any;
      }
      Rng rng = makeRng(g.seed, 77);
      std::array<int, kAllInvalidReasons + 1> hist{};
      const int n = o->queries;
      for (int s = 0; s < n; ++s) {
        const size_t c = std::min(map.size() - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(map.size())));
        ++hist[invalidityReasons(m, p, map.configuration(c))];
      }
      const char* bit_names[4] = {"limit", "manipulability", "self_collision", "table"};
      nlohmann::json reasons;
      for (unsigned r = 0; r <= kAllInvalidReasons; ++r) {
        if (hist[r] == 0 && (r & kTableContact)) continue;  // table combinations only when they occur
        std::string name;
        for (unsigned b = 0; b < 4; ++b)
          if (r & (1u << b)) name += (name.empty() ? "" : "+") + std::string(bit_names[b]);
        reasons[name.empty() ? "valid" : name] = static_cast<double>(hist[r]) / n;
      }
      emitResult({{"command", "robot collision-map explain"},
                  {"map", o->map},
                  {"surface_cells", map.size()},
                  {"limit_margin_rad", p.limit_margin_rad},
                  {"limit_layers_per_joint", layers},
                  {"surface_cells_on_limit_layer_per_joint", per_joint},
                  {"surface_cells_on_any_limit_layer", on_layer},
                  {"samples", n},
                  {"sampled_reason_fractions", reasons}},
                 o->out, g);
    });
  });
  auto* bench = cm->add_subcommand("bench", "Fig 38: k-NN query time vs leaf size (random queries within the grid)");
  addCommon(bench, *o);
  bench->add_option("--map", o->map, "Map file")->required();
  bench->add_option("--k", o->k, "Neighbours (default 500)")->check(CLI::PositiveNumber);
  bench->add_option("--queries", o->queries, "Queries per leaf size (default 1000)")->check(CLI::PositiveNumber);
  bench->add_option("--leaf-sizes", o->leaves, "Comma list of leaf sizes (default 10,20,50,100,200,500,1000)");
  bench->add_option("--index-parts", o->parts, "KD-subtrees (default 0: one per 25e6 cells)")->check(CLI::NonNegativeNumber);
  bench->callback([o, &g] {
    setAction([o, &g] {
      CollisionMap map = loadCollisionMap(o->map);
      nlohmann::json rows = nlohmann::json::array();
      for (double leaf : parseNumberList(o->leaves, "--leaf-sizes")) {
        const auto t0 = std::chrono::steady_clock::now();
        // The loaded index (sidecar) is reused when it already has this leaf size.
        if (map.leafSize() != static_cast<int>(leaf) || (o->parts > 0 && map.indexParts() != o->parts))
          map.buildIndex(static_cast<int>(leaf), o->parts);
        const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        Rng rng = makeRng(g.seed, 38);
        std::vector<double> ms, cpu_ms;  // wall and thread CPU time per query
        std::vector<std::uint32_t> idx;
        std::vector<float> d;
        for (int i = 0; i < o->queries; ++i) {
          Eigen::VectorXd q(kMapDims);
          for (int j = 0; j < kMapDims; ++j) q[j] = uniform(rng, map.grid().lower[j], map.grid().lower[j] + (map.grid().counts[j] - 1) * map.grid().step);
          const auto a = std::chrono::steady_clock::now();
          const double c0 = threadCpuMs();
          map.knn(q, static_cast<size_t>(o->k), idx, d);
          cpu_ms.push_back(threadCpuMs() - c0);
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
        }
        std::sort(cpu_ms.begin(), cpu_ms.end());
        std::sort(ms.begin(), ms.end());
        double mean = 0;
        for (double x : ms) mean += x / ms.size();
        rows.push_back({{"leaf_size", leaf}, {"median_ms", ms[ms.size() / 2]}, {"mean_ms", mean}, {"p99_ms", ms[ms.size() * 99 / 100]},
                        {"index_build_s", build_s}, {"index_bytes", map.indexBytes()}, {"index_parts", map.indexParts()},
                        {"median_cpu_ms", cpu_ms[cpu_ms.size() / 2]}, {"p99_cpu_ms", cpu_ms[cpu_ms.size() * 99 / 100]}});
      }
      emitResult({{"command", "robot collision-map bench"}, {"cells", map.size()}, {"k", o->k}, {"queries", o->queries}, {"rows", rows}}, o->out, g);
    });
  });
}

}  // namespace
PROBGRASP_REGISTER_COMMAND(robot, registerRobot);
}  // namespace probgrasp::cli
