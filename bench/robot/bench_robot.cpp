// FK, Jacobian, capsule self-collision, IK on random reachable Panda poses (issue 6 target:
// >= 99 % valid on 10000 poses, median < 0.3 ms), k-NN on a collision map.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <optional>
#include <string>

#include <algorithm>
#include <chrono>

#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/knn_cache.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"

namespace {
std::string configDir() {
  const char* env = std::getenv("PROBGRASP_CONFIG_DIR");
  return env ? std::string(env) : std::string(PROBGRASP_SOURCE_DIR) + "/configs";
}
}  // namespace

using namespace probgrasp::robot;

namespace {
const RobotModel& panda() {
  static const RobotModel m = loadRobot("panda", configDir());
  return m;
}
Eigen::VectorXd randomQ(probgrasp::Rng& rng) { return randomConfiguration(panda(), rng); }
}  // namespace

static void BM_ForwardKinematics(benchmark::State& s) {
  probgrasp::Rng rng = probgrasp::makeRng(1);
  ChainPoses P;
  const Eigen::VectorXd q = randomQ(rng);
  for (auto _ : s) {
    forwardKinematics(panda(), q, P);
    benchmark::DoNotOptimize(P.T_B_frame.back());
  }
}
BENCHMARK(BM_ForwardKinematics);

static void BM_SelfCollision25Pairs(benchmark::State& s) {
  probgrasp::Rng rng = probgrasp::makeRng(2);
  const ChainPoses P = forwardKinematics(panda(), randomQ(rng));
  SelfCollisionChecker sc(panda());
  for (auto _ : s) benchmark::DoNotOptimize(sc.check(P).min_distance_m);
}
BENCHMARK(BM_SelfCollision25Pairs);

// One IK per iteration; counters report the success rate and median over all poses.
static void BM_IkRandomReachablePoses(benchmark::State& s) {
  probgrasp::Rng rng = probgrasp::makeRng(3);
  IkParams p;
  p.cpu_time_budget = true;  // the 5 ms budget in CPU time: the machine running benches is shared
  std::vector<double> ms;
  int ok = 0, n = 0;
  for (auto _ : s) {
    const Eigen::Isometry3d T = framePose(panda(), randomQ(rng), panda().flangeId());
    p.seed = static_cast<std::uint64_t>(n);
    const auto a = std::chrono::steady_clock::now();
    const IkResult r = solveIk(panda(), T, panda().ready, p);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    ok += r.ok;
    ++n;
  }
  std::sort(ms.begin(), ms.end());
  s.counters["success_rate"] = n ? double(ok) / n : 0;
  s.counters["median_ms"] = ms.empty() ? 0 : ms[ms.size() / 2];
  s.counters["p99_ms"] = ms.empty() ? 0 : ms[ms.size() * 99 / 100];
}
BENCHMARK(BM_IkRandomReachablePoses)->Iterations(10000)->Unit(benchmark::kMicrosecond);

static void BM_MapKnn500(benchmark::State& s) {
  static const CollisionMap map = [] {
    CollisionMapParams p;
    p.step_rad = 15.0 * M_PI / 180.0;
    return buildCollisionMap(panda(), p);
  }();
  CollisionMap& m = const_cast<CollisionMap&>(map);
  m.buildIndex(static_cast<int>(s.range(0)));
  probgrasp::Rng rng = probgrasp::makeRng(4);
  std::vector<std::uint32_t> idx;
  std::vector<float> d;
  for (auto _ : s) {
    map.knn(randomQ(rng), 500, idx, d);
    benchmark::DoNotOptimize(d.data());
  }
  s.counters["cells"] = static_cast<double>(map.size());
}
BENCHMARK(BM_MapKnn500)->Arg(10)->Arg(50)->Arg(100)->Arg(500)->Unit(benchmark::kMicrosecond);

// k = 500 along a 1 kHz-like path (1 mrad steps, 0.5 rad out and back) on the 15 deg map:
// Arg 0 = the KD-tree every query (baseline), Arg k' = KnnCache with k' cached neighbours.
static void BM_MapKnn500Path(benchmark::State& s) {
  static const CollisionMap map = [] {
    CollisionMapParams p;
    p.step_rad = 15.0 * M_PI / 180.0;
    return buildCollisionMap(panda(), p);
  }();
  const size_t kc = static_cast<size_t>(s.range(0));
  std::optional<KnnCache> cache;
  if (kc > 0) cache.emplace(map, 500, kc);
  Eigen::VectorXd dir(6);
  dir << 0.5, -0.3, 0.4, 0.2, -0.5, 0.45;
  dir *= 1e-3 / dir.norm();
  Eigen::VectorXd q = panda().ready.head(6);
  std::vector<std::uint32_t> idx;
  std::vector<float> d;
  long i = 0;
  for (auto _ : s) {
    if (cache) cache->knn(q, idx, d);
    else map.knn(q, 500, idx, d);
    benchmark::DoNotOptimize(d.data());
    q += ((i++ / 500) % 2 == 0) ? dir : Eigen::VectorXd(-dir);
  }
  if (cache) s.counters["hit_rate"] = double(cache->hits()) / double(cache->hits() + cache->misses());
}
BENCHMARK(BM_MapKnn500Path)->Arg(0)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
