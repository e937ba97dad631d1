#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "probgrasp/core/error.hpp"

#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;

namespace {
// A small region around the base-collision zone, coarse enough for brute force.
CollisionMapParams smallParams() { return probgrasp::robot::test::smallRegionParams(15.0); }
}  // namespace

TEST(CollisionMap, GridValueCounts) {
  CollisionMapParams p;
  const GridSpec g = makeGridSpec(panda(), p);
  // 7.5 deg between the real Panda limits (joint 4: -176..-4 deg gives 23, not the thesis's 21).
  const std::array<int, 6> expect = {45, 27, 45, 23, 45, 29};
  for (int j = 0; j < 6; ++j) {
    const double range = panda().joints[j].upper_rad - panda().joints[j].lower_rad;
    EXPECT_EQ(g.counts[j], static_cast<int>(std::floor(range / p.step_rad)) + 1);
    EXPECT_EQ(g.counts[j], expect[j]) << "joint " << j + 1;
  }
}

TEST(CollisionMap, SymmetryBuildAndPruningMatchBruteForce) {
  const RobotModel& m = panda();
  const CollisionMapParams p = smallParams();
  CollisionMapStats st;
  const CollisionMap map = buildCollisionMap(m, p, &st);
  const GridSpec& g = map.grid();
  // Brute force: every cell with the full definition, then explicit neighbour pruning.
  size_t total = 1;
  for (int c : g.counts) total *= static_cast<size_t>(c);
  std::vector<std::uint8_t> invalid(total);
  size_t n_invalid = 0;
  for (size_t c = 0; c < total; ++c) {
    size_t rem = c;
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) {
      q[j] = g.lower[j] + static_cast<double>(rem % static_cast<size_t>(g.counts[j])) * g.step;
      rem /= static_cast<size_t>(g.counts[j]);
    }
    invalid[c] = configurationInvalid(m, p, q);
    n_invalid += invalid[c];
  }
  EXPECT_EQ(st.invalid_cells, static_cast<double>(n_invalid));
  ASSERT_GT(n_invalid, 0u);
  ASSERT_LT(n_invalid, total);
  // Pruning by hand: a cell is kept iff invalid and some +-1 neighbour along one axis is valid.
  std::set<std::vector<int>> expected;
  for (size_t c = 0; c < total; ++c) {
    if (!invalid[c]) continue;
    std::vector<int> idx(6);
    size_t rem = c, stride = 1;
    for (int j = 0; j < 6; ++j) {
      idx[j] = static_cast<int>(rem % static_cast<size_t>(g.counts[j]));
      rem /= static_cast<size_t>(g.counts[j]);
    }
    bool keep = false;
    for (int j = 0; j < 6; ++j) {
      for (int s : {-1, 1}) {
        const int v = idx[j] + s;
        if (v < 0 || v >= g.counts[j]) continue;
        if (!invalid[c + s * static_cast<long>(stride)]) keep = true;
      }
      stride *= static_cast<size_t>(g.counts[j]);
    }
    if (keep) expected.insert(idx);
  }
  std::set<std::vector<int>> got;
  for (size_t i = 0; i < map.size(); ++i) got.insert(std::vector<int>(map.cell(i), map.cell(i) + 6));
  EXPECT_EQ(got.size(), map.size());
  EXPECT_EQ(got, expected);
  EXPECT_LT(map.size(), n_invalid);
}

TEST(CollisionMap, KnnMatchesBruteForceAndFileRoundTrips) {
  const CollisionMap map = buildCollisionMap(panda(), smallParams());
  ASSERT_GT(map.size(), 600u);
  const std::string dir = std::string(PROBGRASP_TEST_TMP);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/small.pgcmap";
  saveCollisionMap(map, path);
  const CollisionMap loaded = loadCollisionMap(path, 4);
  ASSERT_EQ(loaded.size(), map.size());
  probgrasp::Rng rng = probgrasp::makeRng(31, 0);
  std::vector<std::uint32_t> idx, idx2;
  std::vector<float> dist, dist2;
  for (int t = 0; t < 30; ++t) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j)
      q[j] = probgrasp::uniform(rng, map.grid().lower[j],
                                map.grid().lower[j] + (map.grid().counts[j] - 1) * map.grid().step);
    const size_t k = 50;
    map.knn(q, k, idx, dist);
    loaded.knn(q, k, idx2, dist2);
    std::vector<double> brute;
    for (size_t i = 0; i < map.size(); ++i) brute.push_back((map.configuration(i) - q).norm());
    std::sort(brute.begin(), brute.end());
    ASSERT_EQ(idx.size(), k);
    for (size_t i = 0; i < k; ++i) {
      EXPECT_NEAR(dist[i], brute[i], 1e-5);
      EXPECT_NEAR(dist2[i], brute[i], 1e-5);
      EXPECT_NEAR((map.configuration(idx[i]) - q).norm(), brute[i], 1e-5);
    }
  }
}

// The index of the full map is several nanoflann subtrees searched with one shared k-best
// list; its neighbours must be exactly brute force's, for any number of subtrees, and the
// sidecar must restore the same subtrees.
TEST(CollisionMap, PartitionedIndexMatchesBruteForce) {
  CollisionMap map = buildCollisionMap(panda(), smallParams());
  ASSERT_GT(map.size(), 600u);
  const std::string path = std::string(PROBGRASP_TEST_TMP) + "/parts.pgcmap";
  std::filesystem::create_directories(PROBGRASP_TEST_TMP);
  probgrasp::Rng rng = probgrasp::makeRng(32, 0);
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  for (int parts : {1, 2, 5, 13}) {
    map.buildIndex(3, parts);
    ASSERT_EQ(map.indexParts(), parts);
    saveCollisionMap(map, path);
    const CollisionMap loaded = loadCollisionMap(path, 3);
    EXPECT_EQ(loaded.indexParts(), parts);  // from the sidecar, not rebuilt with the default
    for (int t = 0; t < 40; ++t) {
      Eigen::VectorXd q(6);
      // Queries inside and up to 3 steps outside the grid (boxes are then all far).
      for (int j = 0; j < 6; ++j)
        q[j] = probgrasp::uniform(rng, map.grid().lower[j] - 3 * map.grid().step,
                                  map.grid().lower[j] + (map.grid().counts[j] + 2) * map.grid().step);
      const size_t k = (t % 4 == 0) ? map.size() + 7 : static_cast<size_t>(1 + t * 13);  // also more than the cells
      std::vector<double> brute;
      for (size_t i = 0; i < map.size(); ++i) brute.push_back((map.configuration(i) - q).norm());
      std::sort(brute.begin(), brute.end());
      const size_t want = std::min(k, map.size());
      for (const CollisionMap* mp : std::array<const CollisionMap*, 2>{&map, &loaded}) {
        mp->knn(q, k, idx, dist);
        ASSERT_EQ(idx.size(), want) << "parts " << parts;
        std::set<std::uint32_t> unique(idx.begin(), idx.end());
        EXPECT_EQ(unique.size(), want) << "a cell returned twice";
        for (size_t i = 0; i < want; ++i) {
          EXPECT_NEAR(dist[i], brute[i], 1e-5) << "parts " << parts << " rank " << i;
          EXPECT_NEAR((map.configuration(idx[i]) - q).norm(), brute[i], 1e-5);
        }
      }
    }
  }
}

TEST(CollisionMap, CorruptFileIsDataError) {
  const std::string dir = std::string(PROBGRASP_TEST_TMP);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/corrupt.pgcmap";
  {
    std::ofstream f(path);
    f << "{\"format\":\"PGCMAP1\",\"cells\":5,\"counts\":[1,1,1,1,1,1],\"lower_rad\":[0,0,0,0,0,0],\"step_rad\":0.1}\n";
  }
  EXPECT_THROW(loadCollisionMap(path), probgrasp::DataError);
  EXPECT_THROW(loadCollisionMap(dir + "/missing.pgcmap"), probgrasp::DataError);
}

// The cells are stored in the KD-trees' leaf order after an index build (contiguous leaves);
// that must only renumber them: same set of cells, and a memory-mapped map re-indexed with
// another leaf size (copied and reordered) still answers exactly.
TEST(CollisionMap, TreeOrderKeepsCellsAndStaysExact) {
  const CollisionMapParams p = smallParams();
  const CollisionMap built = buildCollisionMap(panda(), p);
  CollisionMapParams no_index = p;
  no_index.leaf_size = 0;
  const CollisionMap grid_order = buildCollisionMap(panda(), no_index);
  ASSERT_EQ(built.size(), grid_order.size());
  std::multiset<std::vector<int>> a, b;
  bool same_order = true;
  for (size_t i = 0; i < built.size(); ++i) {
    a.insert(std::vector<int>(built.cell(i), built.cell(i) + 6));
    b.insert(std::vector<int>(grid_order.cell(i), grid_order.cell(i) + 6));
    same_order = same_order && std::equal(built.cell(i), built.cell(i) + 6, grid_order.cell(i));
  }
  EXPECT_EQ(a, b);
  EXPECT_FALSE(same_order) << "expected the cells renumbered into leaf order";
  const std::string path = std::string(PROBGRASP_TEST_TMP) + "/order.pgcmap";
  std::filesystem::create_directories(PROBGRASP_TEST_TMP);
  saveCollisionMap(built, path);
  const CollisionMap reindexed = loadCollisionMap(path, 5);  // sidecar has leaf 8: rebuilt, reordered
  EXPECT_EQ(reindexed.leafSize(), 5);
  std::multiset<std::vector<int>> c;
  for (size_t i = 0; i < reindexed.size(); ++i) c.insert(std::vector<int>(reindexed.cell(i), reindexed.cell(i) + 6));
  EXPECT_EQ(c, b);
  probgrasp::Rng rng = probgrasp::makeRng(33, 0);
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j)
      q[j] = probgrasp::uniform(rng, reindexed.grid().lower[j],
                                reindexed.grid().lower[j] + reindexed.grid().counts[j] * reindexed.grid().step);
    std::vector<double> brute;
    for (size_t i = 0; i < grid_order.size(); ++i) brute.push_back((grid_order.configuration(i) - q).norm());
    std::sort(brute.begin(), brute.end());
    reindexed.knn(q, 100, idx, dist);
    ASSERT_EQ(idx.size(), 100u);
    for (size_t i = 0; i < idx.size(); ++i) {
      EXPECT_NEAR(dist[i], brute[i], 1e-5);
      EXPECT_NEAR((reindexed.configuration(idx[i]) - q).norm(), brute[i], 1e-5);
    }
  }
}

// The reason breakdown behind `robot collision-map explain`: each bit against its own
// computation, and reasons != 0 exactly when configurationInvalid.
TEST(CollisionMap, InvalidityReasonsMatchTheirDefinitions) {
  const RobotModel& m = panda();
  CollisionMapParams p;
  p.fixed_last_joint_rad = m.ready[6];
  probgrasp::Rng rng = probgrasp::makeRng(34, 0);
  std::array<int, 8> seen{};
  const SelfCollisionChecker checker(m);
  for (int t = 0; t < 3000; ++t) {
    Eigen::VectorXd q6(6);
    for (int j = 0; j < 6; ++j) q6[j] = probgrasp::uniform(rng, m.joints[j].lower_rad, m.joints[j].upper_rad);
    if (t % 3 == 0) q6[t % 6] = m.joints[t % 6].lower_rad + 0.02;  // some near a limit
    const unsigned r = invalidityReasons(m, p, q6);
    EXPECT_EQ(r != 0, configurationInvalid(m, p, q6));
    Eigen::VectorXd q = m.ready;
    q.head(6) = q6;
    bool limit = false;
    for (int j = 0; j < 6; ++j)
      limit = limit || q[j] - m.joints[j].lower_rad < 0.05 || m.joints[j].upper_rad - q[j] < 0.05;
    const ChainPoses P = forwardKinematics(m, q);
    const Eigen::MatrixXd J = jacobian(m, P, m.flangeId());
    const bool low = (J * J.transpose()).determinant() < 0.02 * 0.02;
    EXPECT_EQ((r & kNearJointLimit) != 0, limit);
    EXPECT_EQ((r & kLowManipulability) != 0, low);
    EXPECT_EQ((r & kSelfCollision) != 0, checker.check(P).colliding());
    ++seen[r & 7u];
  }
  for (unsigned bit : {1u, 2u, 4u}) {
    int n = 0;
    for (unsigned r = 0; r < 8; ++r)
      if (r & bit) n += seen[r];
    EXPECT_GT(n, 10) << "reason " << bit << " never exercised";
  }
  // A map's header gives back the parameters it was built with.
  CollisionMapParams small = smallParams();
  small.limit_margin_rad = 0.07;
  small.min_manipulability = 0.03;
  const CollisionMap map = buildCollisionMap(m, small);
  const CollisionMapParams back = collisionMapParamsOf(map);
  EXPECT_DOUBLE_EQ(back.limit_margin_rad, 0.07);
  EXPECT_DOUBLE_EQ(back.min_manipulability, 0.03);
  EXPECT_DOUBLE_EQ(back.fixed_last_joint_rad, m.ready[6]);
  EXPECT_EQ(back.frame, "flange");
  EXPECT_TRUE(std::isnan(back.table_height_m));
}
