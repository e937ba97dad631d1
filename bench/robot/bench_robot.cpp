// FK, capsule self-collision, IK on random reachable Panda poses (issue 6 target: >= 99 %
// valid on 10000 poses, median < 0.3 ms), k-NN on a collision map per leaf size (Fig 38),
// k-NN along a path with KnnCache. The timing home of lib/robot (the CLI has no benches).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <optional>
#include <string>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/knn_cache.hpp"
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

// This thread's CPU time [ms]: query timings that a loaded machine's preemption does not inflate.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// Nearest-rank percentile of sorted v: the smallest value with at least f of the samples
// at or below it (the one convention of every bench row here).
double percentile(const std::vector<double>& v, double f) {
  const size_t rank = static_cast<size_t>(std::ceil(f * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

// Counters <name>_p50, _p90, _p99, _max and _mean of the samples.
void addPercentiles(benchmark::State& s, const std::string& name, std::vector<double> v) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  double mean = 0;
  for (double x : v) mean += x / static_cast<double>(v.size());
  s.counters[name + "_p50"] = percentile(v, 0.5);
  s.counters[name + "_p90"] = percentile(v, 0.9);
  s.counters[name + "_p99"] = percentile(v, 0.99);
  s.counters[name + "_max"] = v.back();
  s.counters[name + "_mean"] = mean;
}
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

// One IK per iteration on FK of uniform random configurations, from the ready seed (what
// `robot ik-bench` measured): success rate, wall time of all solves and of the successful
// ones (p50/p90/p99/max), attempts, the share SLSQP solved. Percentiles: nearest rank.
static void BM_IkRandomReachablePoses(benchmark::State& s) {
  probgrasp::Rng rng = probgrasp::makeRng(3);
  IkParams p;
  p.cpu_time_budget = true;  // the 5 ms budget in CPU time: the machine running benches is shared
  std::vector<double> ms, ms_ok, attempts;
  int ok = 0, n = 0, slsqp = 0;
  for (auto _ : s) {
    const Eigen::Isometry3d T = framePose(panda(), randomQ(rng), panda().flangeId());
    p.seed = static_cast<std::uint64_t>(n);
    const auto a = std::chrono::steady_clock::now();
    const IkResult r = solveIk(panda(), T, panda().ready, p);
    const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
    ms.push_back(t);
    attempts.push_back(r.attempts);
    if (r.ok) {
      ms_ok.push_back(t);
      slsqp += r.solver == "slsqp";
    }
    ok += r.ok;
    ++n;
  }
  s.counters["success_rate"] = n ? double(ok) / n : 0;
  s.counters["slsqp_share"] = ok ? double(slsqp) / ok : 0;
  addPercentiles(s, "ms", ms);
  addPercentiles(s, "ok_ms", ms_ok);
  addPercentiles(s, "attempts", attempts);
}
BENCHMARK(BM_IkRandomReachablePoses)->Iterations(10000)->Unit(benchmark::kMicrosecond);

// Fig 38 (what `robot collision-map bench` measured): k = 500 queries at uniform random
// points of the grid per KD-tree leaf size (the Arg). The map: $PROBGRASP_BENCH_MAP (a
// `robot collision-map build` file, e.g. the 7.5 deg map) or a 15 deg map built here.
// Counters: wall and thread-CPU ms per query (p50/p99, mean), the index build [s] and
// bytes, subtrees, cells. eval/plots/fig38_knn_leaf_size.py plots the JSON
// (--benchmark_out=fig38.json --benchmark_filter=BM_MapKnn500/).
static CollisionMap& benchMap() {
  static CollisionMap map = [] {
    if (const char* file = std::getenv("PROBGRASP_BENCH_MAP"); file && *file) return loadCollisionMap(file);
    CollisionMapParams p;
    p.step_rad = 15.0 * M_PI / 180.0;
    return buildCollisionMap(panda(), p);
  }();
  return map;
}

static void BM_MapKnn500(benchmark::State& s) {
  CollisionMap& map = benchMap();
  const auto t0 = std::chrono::steady_clock::now();
  if (map.leafSize() != static_cast<int>(s.range(0))) map.buildIndex(static_cast<int>(s.range(0)));
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const GridSpec& g = map.grid();
  probgrasp::Rng rng = probgrasp::makeRng(38);
  std::vector<std::uint32_t> idx;
  std::vector<float> d;
  std::vector<double> wall, cpu;
  Eigen::VectorXd q(kMapDims);
  for (auto _ : s) {
    for (int j = 0; j < kMapDims; ++j)
      q[j] = probgrasp::uniform(rng, g.lower[j], g.lower[j] + (g.counts[j] - 1) * g.step);
    const auto a = std::chrono::steady_clock::now();
    const double c0 = threadCpuMs();
    map.knn(q, 500, idx, d);
    cpu.push_back(threadCpuMs() - c0);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    benchmark::DoNotOptimize(d.data());
  }
  addPercentiles(s, "ms", wall);
  addPercentiles(s, "cpu_ms", cpu);
  s.counters["index_build_s"] = build_s;
  s.counters["index_bytes"] = map.indexBytes();
  s.counters["index_parts"] = map.indexParts();
  s.counters["cells"] = static_cast<double>(map.size());
}
BENCHMARK(BM_MapKnn500)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(500)
    ->Arg(1000)
    ->Iterations(1000)
    ->Unit(benchmark::kMicrosecond);

// k = 500 along a 1 kHz-like path (1 mrad steps, 0.5 rad out and back) on the bench map:
// Arg 0 = the KD-tree every query (baseline), Arg k' = KnnCache with k' cached neighbours.
static void BM_MapKnn500Path(benchmark::State& s) {
  const CollisionMap& map = benchMap();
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
    if (cache)
      cache->knn(q, idx, d);
    else
      map.knn(q, 500, idx, d);
    benchmark::DoNotOptimize(d.data());
    q += ((i++ / 500) % 2 == 0) ? dir : Eigen::VectorXd(-dir);
  }
  if (cache) s.counters["hit_rate"] = double(cache->hits()) / double(cache->hits() + cache->misses());
}
BENCHMARK(BM_MapKnn500Path)->Arg(0)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
