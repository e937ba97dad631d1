// The validity decision for an IK solution (planner.hpp solutionAccepted, issue 14 defect 1):
// the exact check of the solution always decides; a collision map only adds a margin. A map
// of surface cells cannot tell the inside of the invalid set from the outside by distance,
// so a configuration deep inside a self-collision region, far from every surface cell,
// must be rejected although its map distance is large.
#include <random>

#include <gtest/gtest.h>

#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/validity.hpp"

using namespace probgrasp;

namespace {

robot::RobotModel panda() { return robot::loadRobot("panda", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

// A configuration in self-collision only (joints inside their limits with margin,
// manipulability fine), found by a seeded search; the search is the test's independent
// reference: robot::solutionInvalidityReasons says why it is invalid.
Eigen::VectorXd selfCollidingConfiguration(const robot::RobotModel& m, const robot::CollisionMapParams& p) {
  std::mt19937_64 rng(7);
  const Eigen::VectorXd lo = m.lower(), hi = m.upper();
  for (int n = 0; n < 200000; ++n) {
    Eigen::VectorXd q(m.dof());
    for (int j = 0; j < m.dof(); ++j) q[j] = std::uniform_real_distribution<double>(lo[j] + 0.2, hi[j] - 0.2)(rng);
    if (robot::solutionInvalidityReasons(m, p, q) == robot::kSelfCollision) return q;
  }
  return {};
}

}  // namespace

TEST(Reachability, ExactCheckDecidesEvenWithACollisionMap) {
  const robot::RobotModel m = panda();
  grasp::Reachability reach;
  reach.robot = &m;
  const Eigen::VectorXd q = selfCollidingConfiguration(m, reach.validity);
  ASSERT_EQ(q.size(), m.dof()) << "no self-colliding configuration found";
  // A map with a single surface cell at the grid's lower corner: far (> 1 rad) from q.
  const robot::GridSpec g = robot::makeGridSpec(m, reach.validity);
  robot::CollisionMap map = robot::collisionMapFromCells(g, std::vector<std::int8_t>(robot::kMapDims, 0), {});
  map.buildIndex(10, 1);
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  map.knn(q, 1, idx, dist);
  ASSERT_EQ(idx.size(), 1u);
  ASSERT_GT(dist[0], 1.0f);  // the old rule (distance > map_min_distance_rad = 0) accepted this
  reach.map = &map;
  for (double margin : {0.0, 0.1}) {
    reach.map_min_distance_rad = margin;
    EXPECT_FALSE(grasp::solutionAccepted(reach, q)) << margin;
  }
  // The ready pose is valid and far from the cell: accepted, with or without the map.
  reach.map_min_distance_rad = 0.0;
  EXPECT_TRUE(grasp::solutionAccepted(reach, m.ready));
  reach.map = nullptr;
  EXPECT_TRUE(grasp::solutionAccepted(reach, m.ready));
  EXPECT_FALSE(grasp::solutionAccepted(reach, q));
  // The map margin only rejects more: a margin larger than the ready pose's distance
  // rejects it.
  reach.map = &map;
  map.knn(m.ready, 1, idx, dist);
  reach.map_min_distance_rad = dist[0] + 0.01;
  EXPECT_FALSE(grasp::solutionAccepted(reach, m.ready));
}
