// planGrasps time versus the number of surface points, on objects fused at the simulation
// scale (0.3 m cube, 80^3 voxels, Table 9): procedural shapes always, YCB meshes from
// the repository's datasets/ycb (visual mesh, else the collision mesh,
// with the URDF's mesh scale). One thread (the target: median < 10 ms on one core
// for a single YCB object). Counters: the planner's stage times per call [ms], surface
// crossings in the box, contacts kept, pairs, pose resolutions, best P_fc.
//
// Series: `PlanRate/<object>/exact|noisy` fuses 16 views x 30 frames at sensor rate
// (bench_sensor_rate_scene.hpp; noise-free repeated frames, or a D435 noise draw per frame),
// like the thesis's input, so that pairs pass the default P_thr; `Plan/<object>` is the
// older series, 24 views fused once each and noise-free (no pair passes 0.85 there, so it
// is measured at P_thr 0.05 too). Scenes are fused on first use (filter to save time).
//
// Baseline in the same process: the pose resolution of one pair with the eq 108 early exit
// (fingers first) against evaluating every pose of the half circle in full.
//
//   build-X/bench/grasp/bench_grasp --benchmark_filter=Plan
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "bench_sensor_rate_scene.hpp"
#include "planner_test_scenes.hpp"
#include "pose_resolution_tuning.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;

namespace {

std::string configDir() {
  if (const char* env = std::getenv("PROBGRASP_CONFIG_DIR"); env && *env) return env;
  // bench/grasp/CMakeLists.txt defines no source dir: configs/ relative to this file.
  return (fs::path(__FILE__).parent_path() / ".." / ".." / "configs").lexically_normal().string();
}

struct BenchScene {
  std::string name;
  TriangleMesh mesh;  // placed: standing on z = 0, centred on the z axis
  Eigen::AlignedBox3d target;
  std::function<grasp_test::FusedScene(const TriangleMesh&)> fuse;
  std::optional<grasp_test::FusedScene> fused_;
  // Fused on first use, so that a filtered run pays only for its scenes.
  const grasp_test::FusedScene& fused() {
    if (!fused_) fused_.emplace(fuse(mesh));
    return *fused_;
  }
};

// Mesh standing on the table: bottom at z = 0, bounding-box centre on the z axis.
TriangleMesh placeOnTable(const TriangleMesh& m) {
  const Eigen::AlignedBox3d b = m.bounds();
  Transform T = Transform::Identity();
  T.translation() = Eigen::Vector3d(-b.center().x(), -b.center().y(), -b.min().z());
  return m.transformed(T);
}

// The URDF's visual mesh scale (scale="sx sy sz"); uniform scales only.
double urdfScale(const fs::path& urdf) {
  std::ifstream in(urdf);
  std::stringstream s;
  s << in.rdbuf();
  std::smatch m;
  const std::string text = s.str();
  if (std::regex_search(text, m, std::regex("scale=\"([0-9.eE+-]+)"))) return std::stod(m[1]);
  return 1.0;
}

std::vector<std::unique_ptr<BenchScene>>& scenes() {
  static std::vector<std::unique_ptr<BenchScene>> s;
  return s;
}

void addScene(const std::string& name, const TriangleMesh& object,
              std::function<grasp_test::FusedScene(const TriangleMesh&)> fuse) {
  auto s = std::make_unique<BenchScene>();
  s->name = name;
  s->mesh = placeOnTable(object);
  s->fuse = std::move(fuse);
  Eigen::AlignedBox3d b = s->mesh.bounds();
  b.min() -= Eigen::Vector3d::Constant(0.01);
  b.max() += Eigen::Vector3d::Constant(0.01);
  b.min().z() = 0.005;  // above the table's crossings
  s->target = b;
  scenes().push_back(std::move(s));
}

const grasp::GripperModel& gripper() {
  static const grasp::GripperModel g = grasp::loadGripperByName("panda_hand", configDir());
  return g;
}

const stats::FcLut& lut() {
  static const stats::FcLut t = grasp::loadOrBuildFcLut("");
  return t;
}

// state.range(0) = P_thr in percent: 85 is the default; noise-free fusion from a few dozen
// views leaves P_fc well below it (the proposed variant's prior dominates), so a low
// threshold is measured as well to exercise the pose resolution on the same volume.
void BM_Plan(benchmark::State& state, BenchScene* s) {
  grasp::GraspParams p;
  p.pairs.p_threshold = static_cast<double>(state.range(0)) / 100.0;
  // range(1): the pose-resolution shortcuts on (bit 0 axis rejection, 1 probe order,
  // 2 hints, 3 brick skipping); 15 = the default, 0 = the plain bounded search (ablation,
  // same results).
  const long mask = state.range(1);
  grasp::tuning::PoseTuning t;
  t.axis_rejection = mask & 1;
  t.probe_order = mask & 2;
  t.hints = mask & 4;
  t.brick_skipping = mask & 8;
  const grasp::tuning::ScopedPoseTuning scoped(t);
  s->fused();  // fuse outside the timed loop
  StageTimer timer;
  grasp::GraspResult r;
  for (auto _ : state) {
    r = grasp::planGrasps(s->fused().volume(), s->fused().params, s->target, gripper(), lut(), p, nullptr, &timer);
    benchmark::DoNotOptimize(r.grasps.data());
  }
  for (const char* stage : {"contacts", "pairs", "ranking", "samples", "poses", "execution", "ik"}) {
    const auto v = timer.samples(stage);
    double total = 0;
    for (double x : v) total += x;
    // Per planGrasps call: "poses" is recorded once per pair resolved.
    state.counters[std::string(stage) + "_ms"] = total / static_cast<double>(state.iterations());
  }
  state.counters["crossings"] = static_cast<double>(r.contacts.crossings);
  state.counters["contacts"] = static_cast<double>(r.contacts.kept);
  state.counters["pairs"] = static_cast<double>(r.pairs);
  state.counters["resolved"] = static_cast<double>(r.pairs_resolved);
  state.counters["grasps"] = static_cast<double>(r.grasps.size());
  state.counters["best_p_fc"] = r.best_p_fc;
  state.counters["free"] = static_cast<double>(r.collision_free);
}

// Issue 14's census: how many of "today's" top-10 grasps (the planner before issue 14: the
// hand box of y +-0.09 m, low-weight voxels free, no approach sweep, no support
// plane, no wrist, no non-maximum suppression) each new check removes. A grasp is identified by its
// contact pair; a baseline grasp missing from a variant's result was removed by what the
// variant adds (only removals change the order before it). Counters: <variant>_removed,
// <variant>_ms (one planGrasps call), and per variant the planner's `removed` reasons on
// stderr.
grasp::GripperModel todaysGripper() {
  grasp::GripperModel g = gripper();
  std::vector<grasp::GripperBox> boxes;
  for (const grasp::GripperBox& b : g.boxes) {
    if (b.finger != 0) {
      boxes.push_back(b);
      continue;
    }
    if (b.name != "hand_body") continue;
    grasp::GripperBox old = b;  // configs/grippers/panda_hand.yaml before issue 14
    old.T_tcp_box = Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.0634));
    old.size_m = Eigen::Vector3d(0.08, 0.18, 0.08);
    boxes.insert(boxes.begin(), old);
  }
  g.boxes = boxes;
  return g;
}

grasp::GraspParams todaysParams() {
  grasp::GraspParams p;
  p.poses.low_weight = grasp::PoseParams::LowWeightRule::Free;
  p.execution.check_approach = false;
  p.execution.check_lift = false;
  p.execution.check_wrist = false;
  p.execution.nms_distance_m = 0;
  return p;
}

void BM_Census(benchmark::State& state, BenchScene* s) {
  s->fused();
  const grasp::GripperModel old_hand = todaysGripper();
  struct Variant {
    const char* name;
    bool new_hand;
    std::function<void(grasp::GraspParams&)> edit;
  };
  using Rule = grasp::PoseParams::LowWeightRule;
  const std::vector<Variant> variants = {
      {"hand_mesh", true, [](grasp::GraspParams&) {}},
      {"low_weight_probability", false, [](grasp::GraspParams& p) { p.poses.low_weight = Rule::Probability; }},
      {"low_weight_mean_sign", false, [](grasp::GraspParams& p) { p.poses.low_weight = Rule::MeanSign; }},
      {"approach", false, [](grasp::GraspParams& p) { p.execution.check_approach = true; }},
      {"plane", false,
       [](grasp::GraspParams& p) {
         p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
       }},
      {"lift", false, [](grasp::GraspParams& p) { p.execution.check_lift = true; }},
      // The wrist (link7 + flange box) against the fused occupied voxels and the table plane.
      {"wrist", false,
       [](grasp::GraspParams& p) {
         p.execution.check_wrist = true;
         p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
       }},
      {"nms", false,
       [](grasp::GraspParams& p) {
         p.execution = grasp::GraspParams{}.execution;
         p.execution.check_approach = false;
         p.execution.check_lift = false;
         p.execution.check_wrist = false;
       }},
      {"all", true,
       [](grasp::GraspParams& p) {
         p = grasp::GraspParams{};
         p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
       }},
  };
  auto key = [](const grasp::Grasp& g) { return std::minmax(g.contact_index[0], g.contact_index[1]); };
  auto timed = [&](const grasp::GripperModel& hand, const grasp::GraspParams& p, double* ms) {
    const auto t0 = std::chrono::steady_clock::now();
    grasp::GraspResult r = grasp::planGrasps(s->fused().volume(), s->fused().params, s->target, hand, lut(), p);
    *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  for (auto _ : state) {
    double ms = 0;
    const grasp::GraspResult base = timed(old_hand, todaysParams(), &ms);
    state.counters["today_ms"] = ms;
    state.counters["today_grasps"] = static_cast<double>(base.grasps.size());
    for (const Variant& v : variants) {
      grasp::GraspParams p = todaysParams();
      v.edit(p);
      const grasp::GraspResult r = timed(v.new_hand ? gripper() : old_hand, p, &ms);
      int removed = 0;
      for (const grasp::Grasp& b : base.grasps) {
        if (!b.feasible) continue;
        const bool kept = std::any_of(r.grasps.begin(), r.grasps.end(),
                                      [&](const grasp::Grasp& g) { return g.feasible && key(g) == key(b); });
        removed += kept ? 0 : 1;
      }
      state.counters[std::string(v.name) + "_removed"] = removed;
      state.counters[std::string(v.name) + "_ms"] = ms;
      std::string why;
      for (const auto& [reason, n] : r.removed) why += " " + reason + "=" + std::to_string(n);
      std::fprintf(stderr, "census %s %s: removed %d of today's %zu; grasps %zu, suppressed %zu, removed:%s\n",
                   s->name.c_str(), v.name, removed, base.grasps.size(), r.grasps.size(), r.suppressed, why.c_str());
    }
  }
}

// One pair on the procedural box (its two x faces, 1 cm below the top).
void BM_ResolvePoseEarlyExit(benchmark::State& state, BenchScene* s) {
  const grasp::PoseParams pp;
  const auto samples = grasp::sampleGripper(gripper(), gripper().max_opening_m, s->fused().params.voxel_size_m);
  const Eigen::Vector3d top(0, 0, s->mesh.bounds().max().z() - 0.01);
  const Eigen::Vector3d half(s->mesh.bounds().sizes().x() / 2, 0, 0);
  for (auto _ : state) {
    grasp::PoseResolver resolver(s->fused().volume(), samples, pp);  // no hints from the last iteration
    const auto r = resolver.resolve(top + half, top - half);
    benchmark::DoNotOptimize(r.sum_value);
  }
  state.counters["points"] = static_cast<double>(samples.points_tcp.size());
}

void BM_EvaluateEveryPoseInFull(benchmark::State& state, BenchScene* s) {
  const grasp::PoseParams pp;
  const auto samples = grasp::sampleGripper(gripper(), gripper().max_opening_m, s->fused().params.voxel_size_m);
  const Eigen::Vector3d top(0, 0, s->mesh.bounds().max().z() - 0.01);
  const Eigen::Vector3d half(s->mesh.bounds().sizes().x() / 2, 0, 0);
  const auto poses = grasp::approachPoses(top + half, top - half, pp);
  const grasp::PoseResolver resolver(s->fused().volume(), samples, pp);
  for (auto _ : state) {
    double best = -1;
    for (const auto& T : poses) {
      const grasp::PoseValue v = resolver.evaluate(T);
      if (v.free() && v.sum_value > best) best = v.sum_value;
    }
    benchmark::DoNotOptimize(best);
  }
}

}  // namespace

int main(int argc, char** argv) {
  lut();  // the default table: built (all cores) and cached on the first run, then loaded
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  std::vector<std::pair<std::string, TriangleMesh>> objects;
  objects.emplace_back("box_4x6x8cm", geometry::makeBox({0.04, 0.06, 0.08}));
  objects.emplace_back("cylinder_r2.5_h10cm", geometry::makeCylinder(0.025, 0.10, 64));
  objects.emplace_back("sphere_r3cm", geometry::makeSphere(0.03));
  const fs::path ycb = fs::path(PROBGRASP_SOURCE_DIR) / "datasets" / "ycb";
  for (const char* name :
       {"YcbMustardBottle", "YcbTomatoSoupCan", "YcbGelatinBox", "YcbPottedMeatCan", "YcbBanana", "YcbPowerDrill"}) {
    const fs::path dir = ycb / name;
    if (!fs::exists(dir / "model.urdf")) {
      std::fprintf(stderr, "bench_planner: %s missing (the repository's YCB objects)\n", (dir / "model.urdf").c_str());
      return 1;
    }
    const fs::path visual = dir / "textured_simple_reoriented.obj";
    const fs::path mesh = fs::exists(visual) ? visual : dir / "collision_vhacd.obj";
    try {
      objects.emplace_back(name, geometry::loadMesh(mesh.string(), urdfScale(dir / "model.urdf")));
    } catch (const Error& e) {
      std::fprintf(stderr, "skipping %s: %s\n", name, e.what());
    }
  }
  // The older series first (scenes()[0] is the box of the ResolvePose benches).
  for (const auto& [name, mesh] : objects)
    addScene("Plan/" + name, mesh,
             [](const TriangleMesh& m) { return grasp_test::fuseObject(m, Transform::Identity()); });
  const size_t old_series = scenes().size();
  for (const bool noisy : {false, true})
    for (const auto& [name, mesh] : objects)
      addScene("PlanRate/" + name + (noisy ? "/noisy" : "/exact"), mesh, [noisy](const TriangleMesh& m) {
        grasp_bench::SensorRateOptions o;
        o.noisy = noisy;
        return grasp_bench::fuseAtSensorRate(m, Transform::Identity(), o);
      });
  const size_t rate_series = scenes().size();
  // D435 noise with the two rings at 45 and 75 deg elevation (issue 14 defect 3: the
  // low-weight rules compared where the side walls are not all seen at grazing incidence).
  for (const auto& [name, mesh] : objects)
    addScene("PlanRate/" + name + "/noisy45-75", mesh, [](const TriangleMesh& m) {
      grasp_bench::SensorRateOptions o;
      o.noisy = true;
      o.elevations_deg = {45, 75};
      return grasp_bench::fuseAtSensorRate(m, Transform::Identity(), o);
    });
  for (size_t i = 0; i < scenes().size(); ++i) {
    auto* b = benchmark::RegisterBenchmark(scenes()[i]->name.c_str(), BM_Plan, scenes()[i].get())
                  ->ArgNames({"p_thr_pct", "shortcuts"})
                  ->Args({85, 15});
    if (i < old_series) b->Args({5, 15});
    if (i >= old_series && i < rate_series)
      b->Args({85, 0})->Args({85, 1})->Args({85, 2})->Args({85, 4})->Args({85, 7})->Args({85, 8});
    b->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
  }
  for (size_t i = old_series; i < scenes().size(); ++i)
    benchmark::RegisterBenchmark(("Census/" + scenes()[i]->name.substr(9)).c_str(), BM_Census, scenes()[i].get())
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ResolvePose/early_exit/box", BM_ResolvePoseEarlyExit, scenes()[0].get())
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("ResolvePose/every_pose_in_full/box", BM_EvaluateEveryPoseInFull, scenes()[0].get())
      ->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
