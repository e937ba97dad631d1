// The eq 108 blocker census (blockers.hpp) on hand-filled volumes: a 1.2 cm high box on a
// table, whose pairs put the fingertips into the table.
#include <gtest/gtest.h>

#include "grasp_test_volumes.hpp"
#include "planner_test_scenes.hpp"
#include "probgrasp/sim/blockers.hpp"
#include "sim_test_scenes.hpp"

namespace probgrasp::sim {
namespace {

namespace tv = grasp::testvol;

struct FlatBox {
  grasp::GripperModel gripper = test::pandaHand();
  fusion::TsdfVolume vol;
  fusion::FusionParams fp;
  grasp::GraspParams gp;
  Eigen::AlignedBox3d box{Eigen::Vector3d(-0.04, -0.04, 0.0), Eigen::Vector3d(0.04, 0.04, 0.02)};
  explicit FlatBox(const Eigen::AlignedBox3d& world)
      : vol(tv::makeVolume(world, 0.00375, 0.01125)), fp(tv::handParams(vol)) {
    // Table top z = 0 below a 6 x 6 x 1.2 cm box; everything deeper than the truncation
    // under the surfaces stays unknown, as fusion leaves it.
    tv::fill(
        vol,
        [](const Eigen::Vector3d& p) {
          return std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.006}, {0.03, 0.03, 0.006}));
        },
        tv::constantWeight(100.f));
    gp.pairs.p_threshold = 0.5;
  }
  nlohmann::json census(double table_z) const {
    return explainBlockers(vol, fp, box, gripper, tv::testLut(), gp, 0.0, gripper.max_opening_m, table_z);
  }
};

long count(const nlohmann::json& total, const char* cls) {
  if (!total.contains(cls)) return 0;
  return total[cls]["finger"].get<long>() + total[cls]["palm"].get<long>();
}

TEST(Blockers, FingertipsInTheTableAreTheTablesVoxels) {
  const FlatBox s(Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, -0.03), Eigen::Vector3d(0.2, 0.2, 0.2)));
  const nlohmann::json c = s.census(0.0);
  ASSERT_GT(c["pairs_examined"].get<int>(), 0) << c.dump();
  EXPECT_EQ(c["free_poses"].get<int>(), 0) << c.dump();
  const nlohmann::json& t = c["best_poses_total"];
  // Contacts at z <= 1.2 cm: the pads reach 9.5 mm below the TCP, into the table's band
  // (measured, mu < 0) and, deeper than the truncation, its unobserved inside.
  EXPECT_GT(count(t, "measured_below_table"), 0) << t.dump();
  EXPECT_GT(t["measured_below_table"]["finger"].get<long>(), 0) << t.dump();
  // Nothing else blocks: the cube holds the hand, the pads clear the box's sides.
  for (const char* other : {"outside", "unobserved_above_table", "measured_target", "measured_other", "low_weight"})
    EXPECT_EQ(count(t, other), 0) << other << " " << t.dump();
  // Without a table height the same points are named by what the volume knows.
  const nlohmann::json n = s.census(NAN)["best_poses_total"];
  EXPECT_EQ(count(n, "measured_below_table") + count(n, "unobserved_below_table"), 0) << n.dump();
  EXPECT_EQ(count(n, "measured_other") + count(n, "unobserved_above_table"),
            count(t, "measured_below_table") + count(t, "unobserved_below_table"))
      << n.dump();
}

TEST(Blockers, APalmBeyondTheCubeIsOutside) {
  // A 10 cm cube around the box: the 21 cm wide palm of every pose sticks out.
  const FlatBox s(Eigen::AlignedBox3d(Eigen::Vector3d(-0.05, -0.05, -0.03), Eigen::Vector3d(0.05, 0.05, 0.07)));
  const nlohmann::json t = s.census(0.0)["best_poses_total"];
  EXPECT_GT(t["outside"]["palm"].get<long>(), 0) << t.dump();
}

}  // namespace
}  // namespace probgrasp::sim
