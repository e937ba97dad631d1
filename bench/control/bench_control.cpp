// One controller cycle (eq 89) including the k = 500 nearest-neighbour query (target < 1 ms).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "probgrasp/control/controller.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/kinematics.hpp"

namespace {
std::string configDir() {
  const char* env = std::getenv("PROBGRASP_CONFIG_DIR");
  return env ? std::string(env) : std::string(PROBGRASP_SOURCE_DIR) + "/configs";
}
}  // namespace

using namespace probgrasp;

// Args: law (1 proposed, 0 potential field), neighbour cache (k' cached, 0: tree every step).
// The configuration moves 1 mrad per step along a fixed direction and back (a 1 kHz path),
// so the cache sees the small steps it is made for; the hit rate is a counter.
static void BM_ControllerStep(benchmark::State& s) {
  static const robot::RobotModel m = robot::loadRobot("panda", configDir());
  static const robot::CollisionMap map = [] {
    robot::CollisionMapParams p;
    p.step_rad = 15.0 * M_PI / 180.0;
    return robot::buildCollisionMap(m, p);
  }();
  control::ControllerParams p;
  p.law = s.range(0) ? control::Law::kProposed : control::Law::kPotentialField;
  p.k = 500;
  p.knn_cache = static_cast<size_t>(s.range(1));
  p.alpha = 0.1;
  p.scan_target = Eigen::Vector3d(0.35, 0.3, 0.1);
  p.goal_position = Eigen::Vector3d(-0.15, 0.35, 0.45);
  control::Controller c(m, &map, p);
  Eigen::VectorXd dir = Eigen::VectorXd::Zero(m.dof());
  dir.head(6) << 0.5, -0.3, 0.4, 0.2, -0.5, 0.45;
  dir *= 1e-3 / dir.norm();
  Eigen::VectorXd q = m.ready;
  long i = 0;
  for (auto _ : s) {
    benchmark::DoNotOptimize(c.step(q).qdot.data());
    q += ((i++ / 500) % 2 == 0) ? dir : Eigen::VectorXd(-dir);  // 0.5 rad out and back
  }
  s.counters["cache_hit_rate"] = c.knnQueries() ? double(c.knnCacheHits()) / double(c.knnQueries()) : 0.0;
}
BENCHMARK(BM_ControllerStep)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 2000})
    ->Args({1, 2000})
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
