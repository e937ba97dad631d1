// The collision-map cache (collision_map_cache.hpp) and the explain breakdown, on small maps.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/collision_map_cache.hpp"
#include "probgrasp/robot/collision_map_explain.hpp"
#include "probgrasp/robot/validity.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;
namespace fs = std::filesystem;

namespace {
CollisionMapParams tinyParams() { return probgrasp::robot::test::smallRegionParams(30.0); }

std::set<std::vector<int>> cellsOf(const CollisionMap& map) {
  std::set<std::vector<int>> out;
  for (size_t i = 0; i < map.size(); ++i) out.insert(std::vector<int>(map.cell(i), map.cell(i) + kMapDims));
  return out;
}
}  // namespace

TEST(CollisionMapCache, KeyHoldsEveryBuildParameterAndTheModel) {
  const RobotModel& m = panda();
  const CollisionMapParams p = tinyParams();
  const std::string base = collisionMapCacheName(m, p);
  EXPECT_EQ(base, collisionMapCacheName(m, tinyParams()));
  EXPECT_EQ(base.rfind("panda_30deg_", 0), 0u) << base;
  std::set<std::string> names = {base};
  auto changed = [&](auto edit) {
    CollisionMapParams q = tinyParams();
    edit(q);
    return collisionMapCacheName(m, q);
  };
  names.insert(changed([](CollisionMapParams& q) { q.step_rad *= 0.5; }));
  names.insert(changed([](CollisionMapParams& q) { q.limit_margin_rad = 0.06; }));
  names.insert(changed([](CollisionMapParams& q) { q.min_manipulability = 0.03; }));
  names.insert(changed([](CollisionMapParams& q) { q.frame = "hand"; }));
  names.insert(changed([](CollisionMapParams& q) { q.fixed_last_joint_rad = 0.1; }));
  names.insert(changed([](CollisionMapParams& q) { q.table_height_m = 0.0; }));
  names.insert(changed([](CollisionMapParams& q) { q.region_upper_rad[0] = 0.5; }));
  names.insert(changed([](CollisionMapParams& q) { q.leaf_size = 9; }));
  EXPECT_EQ(names.size(), 9u);
  // The ready joint 7 is the default: naming it explicitly is the same map.
  EXPECT_EQ(changed([&](CollisionMapParams& q) { q.fixed_last_joint_rad = m.ready[6]; }), base);
  RobotModel other = m;
  other.capsules[0].radius_m += 0.01;
  EXPECT_NE(collisionMapCacheName(other, p), base);
  other = m;
  other.joints[3].upper_rad -= 0.01;
  EXPECT_NE(collisionMapCacheName(other, p), base);
}

TEST(CollisionMapCache, BuildsOnceThenLoadsTheSameMap) {
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "collision_map_cache";
  fs::remove_all(dir);
  const RobotModel& m = panda();
  const CollisionMapParams p = tinyParams();
  CachedMapInfo first, second;
  const CollisionMap a = loadOrBuildCollisionMap(m, p, &first, dir);
  EXPECT_TRUE(first.built);
  EXPECT_EQ(first.path, (dir / collisionMapCacheName(m, p)).string());
  EXPECT_TRUE(fs::exists(first.path));
  EXPECT_TRUE(fs::exists(first.path + ".kdtree"));
  EXPECT_EQ(first.stats.surface_cells, static_cast<double>(a.size()));
  const CollisionMap b = loadOrBuildCollisionMap(m, p, &second, dir);
  EXPECT_FALSE(second.built);
  EXPECT_EQ(second.path, first.path);
  ASSERT_GT(a.size(), 0u);
  EXPECT_EQ(cellsOf(a), cellsOf(b));
  EXPECT_EQ(cellsOf(a), cellsOf(buildCollisionMap(m, p)));
  std::vector<std::uint32_t> ia, ib;
  std::vector<float> da, db;
  a.knn(m.ready, 20, ia, da);
  b.knn(m.ready, 20, ib, db);
  EXPECT_EQ(da, db);
  // Other parameters: another file, built anew.
  CollisionMapParams q = p;
  q.limit_margin_rad = 0.08;
  CachedMapInfo third;
  loadOrBuildCollisionMap(m, q, &third, dir);
  EXPECT_TRUE(third.built);
  EXPECT_NE(third.path, first.path);
  fs::remove_all(dir);
}

// explain: every surface cell is invalid under the map's own parameters (no "valid"
// samples), the limit-layer counts equal a direct count with nearJointLimit.
TEST(CollisionMapExplain, SurfaceCellsAreInvalidAndLayersCountExactly) {
  const RobotModel& m = panda();
  CollisionMapParams p = tinyParams();
  p.step_rad = 15.0 * M_PI / 180.0;
  const CollisionMap map = buildCollisionMap(m, p);
  const CollisionMapExplanation e = explainCollisionMap(m, map, 300, 5);
  EXPECT_EQ(e.surface_cells, map.size());
  EXPECT_EQ(e.reason_counts[0], 0);
  int total = 0;
  for (int c : e.reason_counts) total += c;
  EXPECT_EQ(total, 300);
  size_t any = 0;
  for (size_t c = 0; c < map.size(); ++c) {
    const Eigen::VectorXd q = mapConfiguration(m, collisionMapParamsOf(map), map.configuration(c));
    any += nearJointLimit(m, q, p.limit_margin_rad, kMapDims);
  }
  EXPECT_EQ(e.on_any_limit_layer, any);
  const nlohmann::json j = e.toJson();
  EXPECT_EQ(j.at("sampled_reason_fractions").at("valid").get<double>(), 0.0);
  EXPECT_TRUE(j.at("surface_cells").is_number_integer());
  // Same seed, same breakdown.
  EXPECT_EQ(explainCollisionMap(m, map, 300, 5).reason_counts, e.reason_counts);
}
