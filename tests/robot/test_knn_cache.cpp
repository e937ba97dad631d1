#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/knn_cache.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;

namespace {
const CollisionMap& smallMap() {
  static const CollisionMap map = [] {
    CollisionMapParams p;
    p.step_rad = 15.0 * M_PI / 180.0;
    p.region_lower_rad = {-0.6, -1.77, -0.5, -3.08, -0.5, -0.02};
    p.region_upper_rad = {0.6, 0.2, 0.5, -1.5, 0.5, 3.76};
    p.leaf_size = 8;
    return buildCollisionMap(panda(), p);
  }();
  return map;
}

std::vector<double> bruteForce(const CollisionMap& map, const Eigen::VectorXd& q) {
  std::vector<double> d;
  for (size_t i = 0; i < map.size(); ++i) d.push_back((map.configuration(i) - q.head(6)).norm());
  std::sort(d.begin(), d.end());
  return d;
}

// Compares one answer with brute force: same distances, distinct cells at those distances.
void expectExact(const CollisionMap& map, const Eigen::VectorXd& q, size_t k, const std::vector<std::uint32_t>& idx,
                 const std::vector<float>& dist, int step) {
  const std::vector<double> brute = bruteForce(map, q);
  const size_t want = std::min(k, map.size());
  ASSERT_EQ(idx.size(), want) << "step " << step;
  ASSERT_EQ(dist.size(), want);
  EXPECT_EQ(std::set<std::uint32_t>(idx.begin(), idx.end()).size(), want) << "a cell returned twice";
  for (size_t i = 0; i < want; ++i) {
    ASSERT_NEAR(dist[i], brute[i], 1e-5) << "step " << step << " rank " << i;
    ASSERT_NEAR((map.configuration(idx[i]) - q.head(6)).norm(), brute[i], 1e-5) << "step " << step << " rank " << i;
  }
}
}  // namespace

// A path of small steps (as at 1 kHz) with some larger jumps: every answer must be brute
// force's k-NN, most from the cache, and the large jumps must force tree queries.
TEST(KnnCache, PathAnswersMatchBruteForce) {
  const CollisionMap& map = smallMap();
  ASSERT_GT(map.size(), 600u);
  const size_t k = 50;
  KnnCache cache(map, k, 200);
  probgrasp::Rng rng = probgrasp::makeRng(61, 0);
  const GridSpec& g = map.grid();
  Eigen::VectorXd q = panda().ready;
  for (int j = 0; j < 6; ++j) q[j] = g.lower[j] + 0.5 * (g.counts[j] - 1) * g.step;
  Eigen::VectorXd dir = Eigen::VectorXd::Zero(7);
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  int jumps = 0;
  for (int s = 0; s < 3000; ++s) {
    if (s % 100 == 0) {  // new heading
      for (int j = 0; j < 6; ++j) dir[j] = probgrasp::uniform(rng, -1.0, 1.0);
      dir.normalize();
    }
    // Mostly 1-5 mrad steps, sometimes 0.1-0.4 rad (a larger jump than the cache covers).
    const bool jump = s % 250 == 249;
    jumps += jump;
    q += dir * (jump ? probgrasp::uniform(rng, 0.1, 0.4) : probgrasp::uniform(rng, 0.001, 0.005));
    for (int j = 0; j < 6; ++j) {  // bounce inside the grid box
      const double lo = g.lower[j], hi = g.lower[j] + (g.counts[j] - 1) * g.step;
      if (q[j] < lo || q[j] > hi) {
        dir[j] = -dir[j];
        q[j] = std::clamp(q[j], lo, hi);
      }
    }
    cache.knn(q, idx, dist);
    expectExact(map, q, k, idx, dist, s);
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(cache.hits() + cache.misses(), 3000u);
  EXPECT_GT(cache.hits(), 2000u);
  EXPECT_GE(cache.misses(), static_cast<size_t>(jumps));  // every jump leaves the cached ball
}

// Random far-apart queries: the cache must fall back to the tree (no hit can be justified).
TEST(KnnCache, FarQueriesMissAndStayExact) {
  const CollisionMap& map = smallMap();
  KnnCache cache(map, 20, 40);
  probgrasp::Rng rng = probgrasp::makeRng(62, 0);
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  for (int s = 0; s < 50; ++s) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j)
      q[j] = probgrasp::uniform(rng, map.grid().lower[j],
                                map.grid().lower[j] + (map.grid().counts[j] - 1) * map.grid().step);
    cache.knn(q, idx, dist);
    expectExact(map, q, 20, idx, dist, s);
  }
  EXPECT_GT(cache.misses(), 40u);
}

// k at least the map size: everything is cached, every later query is a hit and exact.
TEST(KnnCache, WholeMapCachedAlwaysHits) {
  const CollisionMap& map = smallMap();
  KnnCache cache(map, map.size() + 3, 10);
  probgrasp::Rng rng = probgrasp::makeRng(63, 0);
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  for (int s = 0; s < 5; ++s) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = probgrasp::uniform(rng, -1.0, 1.0);
    cache.knn(q, idx, dist);
    expectExact(map, q, map.size() + 3, idx, dist, s);
  }
  EXPECT_EQ(cache.misses(), 1u);
  EXPECT_EQ(cache.hits(), 4u);
}
