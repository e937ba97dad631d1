// Pose resolution (eq 108-109, note 17) on hand-built volumes: the half-circle grid, the
// collision test against an analytic signed distance, unknown space, and the choice of
// the largest sum.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "planner_test_scenes.hpp"
#include "pose_test_support.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using namespace pose_test;
using grasp_test::analyticVolume;
using grasp_test::boxSdf;
using grasp_test::tableSdf;

namespace {

constexpr double kH = 0.00375;   // simulation voxel size (Table 9)
constexpr double kXi = 0.01125;  // 3 voxels
const Eigen::AlignedBox3d kWorld(Eigen::Vector3d(-0.15, -0.15, 0.0), Eigen::Vector3d(0.15, 0.15, 0.3));
// A 4 x 4 x 6 cm box standing on a table whose top is at z = 0.02.
const Eigen::Vector3d kBoxCentre(0, 0, 0.05), kBoxHalf(0.02, 0.02, 0.03);
constexpr double kTableTop = 0.02;

double sceneSdf(const Eigen::Vector3d& p) { return std::min(tableSdf(p, kTableTop), boxSdf(p, kBoxCentre, kBoxHalf)); }

GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

const fusion::TsdfVolume& tableScene() {
  static const auto vol = analyticVolume(kWorld, kH, kXi, sceneSdf);
  return *vol;
}

// The pose resolution's answer by exhaustion over the candidate poses (eq 108 with the
// minimum, eq 109 with the largest sum, the first of equal sums).
int bruteForceWinner(const fusion::TsdfVolume& vol, const GripperSamples& s, const Eigen::Vector3d& p1,
                     const Eigen::Vector3d& p2, const PoseParams& pp, double* best_sum) {
  const auto poses = approachPoses(p1, p2, pp);
  int best = -1;
  for (size_t k = 0; k < poses.size(); ++k) {
    const PoseValue v = evaluateOnce(vol, s, poses[k], pp);
    if (v.free() && (best < 0 || v.sum_value > *best_sum)) {
      best = static_cast<int>(k);
      *best_sum = v.sum_value;
    }
  }
  return best;
}

}  // namespace

TEST(PoseResolution, HalfCircleGridAndFrames) {
  PoseParams pp;
  const Eigen::Vector3d p1(0.03, 0.01, 0.1), p2(-0.02, -0.015, 0.085);  // tilted axis
  const auto poses = approachPoses(p1, p2, pp);
  ASSERT_EQ(poses.size(), 19u);  // pi / (pi/18) + 1
  const Eigen::Vector3d y = (p1 - p2).normalized();
  const Eigen::Vector3d u = (pp.up - pp.up.dot(y) * y).normalized();
  for (size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Matrix3d R = poses[k].linear();
    EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_TRUE(R.col(1).isApprox(y, 1e-12));
    EXPECT_TRUE(R.col(0).isApprox(y.cross(R.col(2)), 1e-12));
    EXPECT_TRUE(poses[k].translation().isApprox(0.5 * (p1 + p2), 1e-15));
    // The approach never points up (palm side up) and its elevation below the
    // horizontal is phi_k = k pi/18.
    EXPECT_NEAR(-R.col(2).dot(u), std::sin(k * M_PI / 18), 1e-12);
    if (k > 0) {
      EXPECT_NEAR(std::acos(std::clamp(R.col(2).dot(poses[k - 1].linear().col(2)), -1.0, 1.0)), M_PI / 18, 1e-9);
    }
  }
  EXPECT_TRUE(poses[9].linear().col(2).isApprox(-u, 1e-12));                          // straight down
  EXPECT_TRUE(poses[0].linear().col(2).isApprox(-poses[18].linear().col(2), 1e-12));  // both horizontal
  // Another step: round(pi / step) + 1 poses.
  pp.angle_step_rad = M_PI / 4;
  EXPECT_EQ(approachPoses(p1, p2, pp).size(), 5u);
}

TEST(PoseResolution, AxisParallelToUpHasNoPose) {
  PoseParams pp;
  const ScopedPoseTuning all(exhaustive());
  const auto vol = analyticVolume(kWorld, kH, kXi, [](const Eigen::Vector3d&) { return 1.0; });
  const GripperSamples s = sampleGripper(panda(), 0.08, kH);
  const Eigen::Vector3d a(0, 0, 0.1), b(0, 0, 0.15);
  EXPECT_TRUE(approachPoses(a, b, pp).empty());
  const ResolvedPose r = resolveOnce(*vol, s, a, b, pp);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.poses_tested, 0);
  // Slightly tilted, the half circle exists again; in free space every pose is free and
  // the sums tie, so the approach straight down (k = 9) wins.
  const ResolvedPose t = resolveOnce(*vol, s, a, Eigen::Vector3d(0.001, 0, 0.15), pp);
  EXPECT_TRUE(t.found);
  EXPECT_EQ(t.poses_tested, 19);
  EXPECT_EQ(t.poses_free, 19);
  EXPECT_DOUBLE_EQ(t.approach_angle_rad, 9 * (M_PI / 18));
  EXPECT_DOUBLE_EQ(t.sum_value, static_cast<double>(s.points_tcp.size()));
  EXPECT_DOUBLE_EQ(t.min_value, 1.0);
  EXPECT_DOUBLE_EQ(t.clearance_m, kXi);
}

TEST(PoseResolution, TopApproachWinsForAnIsolatedBox) {
  // Thesis Fig 46: contacts on two opposite side faces, 1 cm below the top. With a
  // truncation (5 cm) larger than the clearances involved, the sums are not saturated and
  // the top approach is the strict maximum of eq 109.
  const double xi = 0.05;
  const auto vol = analyticVolume(kWorld, kH, xi, sceneSdf);
  PoseParams pp;
  const ScopedPoseTuning all(exhaustive());
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  const Eigen::Vector3d p1(0, 0.02, 0.07), p2(0, -0.02, 0.07);
  const ResolvedPose r = resolveOnce(*vol, s, p1, p2, pp);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.approach_angle_rad, M_PI / 2, 1e-12);
  EXPECT_TRUE(r.T_W_tcp.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  double sum = 0;
  EXPECT_EQ(bruteForceWinner(*vol, s, p1, p2, pp, &sum), 9);
  EXPECT_DOUBLE_EQ(sum, r.sum_value);
  // Strict: every other free pose sums less.
  const auto poses = approachPoses(p1, p2, pp);
  int free = 0;
  for (size_t k = 0; k < poses.size(); ++k) {
    const PoseValue v = evaluateOnce(*vol, s, poses[k], pp);
    if (v.free()) ++free;
    if (k != 9 && v.free()) {
      EXPECT_LT(v.sum_value, r.sum_value) << k;
    }
  }
  EXPECT_EQ(free, r.poses_free);
  EXPECT_GT(r.poses_free, 1);  // others are free too, the sum decides
  const PoseValue winner = evaluateOnce(*vol, s, r.T_W_tcp, pp);
  EXPECT_EQ(winner.min_value, r.min_value);
  EXPECT_EQ(winner.sum_value, r.sum_value);
  EXPECT_DOUBLE_EQ(r.clearance_m, r.min_value * xi);
  EXPECT_GT(r.min_value, 0.0);
  // At the simulation truncation (3 voxels) the free poses near the top all read 1 at
  // every point and tie: the tie-break picks straight down as well.
  const ResolvedPose t = resolveOnce(tableScene(), s, p1, p2, pp);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(t.approach_angle_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(t.sum_value, static_cast<double>(s.points_tcp.size()));
}

TEST(PoseResolution, PosesHittingTheTableOrTheObjectAreRejected) {
  // For each candidate pose, the analytic signed distance at the gripper points decides
  // wherever it is unambiguous at the voxel scale: a point more than one voxel inside the
  // table or the box makes the nearest voxel negative (rejected); every point more than one
  // voxel outside makes every voxel read positive (free).
  const fusion::TsdfVolume& vol = tableScene();
  const PoseParams pp;
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  int rejected = 0, free = 0;
  for (double z : {0.03, 0.05, 0.07}) {
    for (double yaw : {0.0, 0.4}) {
      const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0);
      // Contacts on the box surface along d: the box's extent along d through its axis.
      const double reach = std::min(kBoxHalf.x() / std::max(std::abs(d.x()), 1e-9), kBoxHalf.y() / std::abs(d.y()));
      const Eigen::Vector3d c(0, 0, z);
      const Eigen::Vector3d p1 = c + reach * d, p2 = c - reach * d;
      bool any_free = false;
      for (const Eigen::Isometry3d& T : approachPoses(p1, p2, pp)) {
        double min_sdf = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& q : s.points_tcp) min_sdf = std::min(min_sdf, sceneSdf(T * q));
        const double mn = evaluateOnce(vol, s, T, pp).min_value;
        if (min_sdf < -kH) {
          EXPECT_LE(mn, 0.0) << "z " << z << " yaw " << yaw;
          ++rejected;
        } else if (min_sdf > kH) {
          EXPECT_GT(mn, 0.0) << "z " << z << " yaw " << yaw;
          ++free;
        }
        any_free = any_free || mn > 0;
      }
      const ResolvedPose r = resolveOnce(vol, s, p1, p2, pp);
      EXPECT_EQ(r.found, any_free);
    }
  }
  EXPECT_GT(rejected, 20);
  EXPECT_GT(free, 5);
  // 1 cm above the table every approach hits the table (sideways) or the box (from above).
  const ResolvedPose low = resolveOnce(vol, s, Eigen::Vector3d(0, 0.02, 0.03), Eigen::Vector3d(0, -0.02, 0.03), pp);
  EXPECT_FALSE(low.found);
  EXPECT_EQ(low.poses_tested, 19);
  EXPECT_EQ(low.poses_free, 0);
}

TEST(PoseResolution, UnknownSpaceBlocksPoses) {
  PoseParams pp;
  const ScopedPoseTuning all(exhaustive());
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  const Eigen::Vector3d p1(0, 0.02, 0.07), p2(0, -0.02, 0.07);
  // Unknown space above the box (never observed): the top approach goes.
  auto vol = analyticVolume(kWorld, kH, kXi, sceneSdf);
  grasp_test::markUnknown(*vol,
                          Eigen::AlignedBox3d(Eigen::Vector3d(-0.06, -0.1, 0.1), Eigen::Vector3d(0.06, 0.1, 0.3)));
  const ResolvedPose r = resolveOnce(*vol, s, p1, p2, pp);
  const ResolvedPose known = resolveOnce(tableScene(), s, p1, p2, pp);
  ASSERT_TRUE(known.found);
  EXPECT_LT(r.poses_free, known.poses_free);
  if (r.found) {
    EXPECT_GT(std::abs(r.approach_angle_rad - M_PI / 2), 0.1);
  }
  // A volume that is unknown everywhere (allocated, W = 0) admits no pose at all, nor
  // does a sparse one with nothing allocated.
  const fusion::TsdfVolume unknown(kWorld, kH, kXi, {0.f, 0.f}, 1e10, true);
  const ResolvedPose u = resolveOnce(unknown, s, p1, p2, pp);
  EXPECT_FALSE(u.found);
  EXPECT_EQ(u.poses_tested, 19);
  const fusion::TsdfVolume empty(kWorld, kH, kXi, {0.f, 0.f}, 1e10, false);
  EXPECT_FALSE(resolveOnce(empty, s, p1, p2, pp).found);
}

TEST(PoseResolution, KnownFreeCountsAsOneAndOutsideAsUnknown) {
  // Known-free voxels (mu = NaN) read +1, so the sum over a free volume is the point count.
  fusion::TsdfVolume vol(kWorld, kH, kXi, {std::numeric_limits<float>::quiet_NaN(), 0.f}, 1e10, true);
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  PoseParams pp;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // approach down
  T.translation() = Eigen::Vector3d(0, 0, 0.1);
  const PoseValue v = evaluateOnce(vol, s, T, pp);
  EXPECT_DOUBLE_EQ(v.min_value, 1.0);
  EXPECT_DOUBLE_EQ(v.sum_value, static_cast<double>(s.points_tcp.size()));
  // Near the top of the box the palm leaves the volume: occupied by default, free when
  // the caller says the outside is free.
  T.translation() = Eigen::Vector3d(0, 0, 0.25);
  EXPECT_DOUBLE_EQ(evaluateOnce(vol, s, T, pp).min_value, 0.0);
  pp.outside_is_occupied = false;
  EXPECT_DOUBLE_EQ(evaluateOnce(vol, s, T, pp).min_value, 1.0);
}

TEST(PoseResolution, ValueGridGivesTheVolumesAnswers) {
  // The flat copy (whole region, and a region too small for the gripper so that most
  // look-ups fall back to the volume) must reproduce the volume overloads exactly.
  auto vol = analyticVolume(kWorld, kH, kXi, sceneSdf);
  grasp_test::markUnknown(*vol, Eigen::AlignedBox3d(Eigen::Vector3d(0.0, -0.1, 0.1), Eigen::Vector3d(0.06, 0.1, 0.3)));
  const PoseParams pp;
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  const PoseValueGrid whole(*vol, kWorld, pp);
  const PoseValueGrid part(
      *vol, Eigen::AlignedBox3d(Eigen::Vector3d(-0.03, -0.03, 0.03), Eigen::Vector3d(0.03, 0.03, 0.09)), pp);
  EXPECT_EQ(whole.voxels(), 80u * 80u * 80u);
  EXPECT_LT(part.voxels(), whole.voxels() / 50);
  int found = 0;
  for (double z : {0.03, 0.05, 0.07})
    for (double yaw : {0.0, 0.4, 1.2}) {
      const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0), c(0.002, -0.001, z);
      const Eigen::Vector3d p1 = c + 0.02 * d, p2 = c - 0.02 * d;
      const ResolvedPose ref = resolveOnce(*vol, s, p1, p2, pp);
      for (const PoseValueGrid* grid : {&whole, &part}) {
        const ResolvedPose r = resolveOnce(*grid, s, p1, p2, pp);
        EXPECT_EQ(r.found, ref.found);
        EXPECT_EQ(r.poses_free, ref.poses_free);
        EXPECT_EQ(r.sum_value, ref.sum_value);
        EXPECT_EQ(r.min_value, ref.min_value);
        EXPECT_EQ(r.approach_angle_rad, ref.approach_angle_rad);
      }
      found += ref.found;
    }
  EXPECT_GT(found, 0);
}

TEST(PoseResolution, BoundedSearchFindsTheExhaustiveWinner) {
  for (double xi : {kXi, 0.05}) {
    auto vol = analyticVolume(kWorld, kH, xi, sceneSdf);
    const PoseParams fast;
    const GripperModel g = panda();
    const GripperSamples s = sampleGripper(g, 0.08, kH);
    int found = 0;
    for (double z : {0.03, 0.05, 0.07, 0.078})
      for (double yaw : {0.0, 0.3, 0.9}) {
        const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0), c(0.001, 0.002, z);
        const ResolvedPose a = resolveOnce(*vol, s, c + 0.021 * d, c - 0.021 * d, fast);
        const ResolvedPose b = resolveOnce(*vol, s, c + 0.021 * d, c - 0.021 * d, fast, exhaustive());
        EXPECT_EQ(a.found, b.found);
        EXPECT_EQ(a.sum_value, b.sum_value);
        EXPECT_EQ(a.min_value, b.min_value);
        EXPECT_EQ(a.approach_angle_rad, b.approach_angle_rad);
        EXPECT_LE(a.poses_tested, b.poses_tested);
        found += b.found;
      }
    EXPECT_GT(found, 3);
  }
}

TEST(PoseResolution, AxisPointsAreFixedByEveryPose) {
  // The near-axis samples exist (the rubber tips' middle column) and really are read at
  // one voxel by every pose when the TCP and axis are generic: their 19 images coincide
  // to rounding (distance from the axis <= h/2, moved by at most that circle's chord).
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  ASSERT_FALSE(s.near_axis.empty());
  for (const std::uint32_t i : s.near_axis) {
    EXPECT_LE(std::hypot(s.points_tcp[i].x(), s.points_tcp[i].z()), 0.5 * kH);
    EXPECT_GT(std::abs(s.points_tcp[i].y()), 0.04 - 1e-9);  // in a finger, beyond the contact
  }
  const PoseParams pp;
  const auto poses = approachPoses(Eigen::Vector3d(0.01, 0.03, 0.1), Eigen::Vector3d(0.0, -0.01, 0.09), pp);
  for (const std::uint32_t i : s.near_axis) {
    double spread = 0;
    for (const auto& T : poses) spread = std::max(spread, (T * s.points_tcp[i] - poses[0] * s.points_tcp[i]).norm());
    EXPECT_LE(spread, 2 * 0.5 * kH + 1e-12);
  }
}

TEST(PoseResolution, AxisRejectionAndHintsMatchTheExhaustiveSearch) {
  // A slab wider than the opening on the table, plus the box: pairs whose axis runs on
  // inside the slab beyond a contact are rejected on the axis; every answer (found, sum,
  // min, angle, free count when found by both) equals the exhaustive search's.
  auto slabSdf = [](const Eigen::Vector3d& p) {
    return std::min(sceneSdf(p), boxSdf(p, Eigen::Vector3d(0.06, 0, 0.04), Eigen::Vector3d(0.05, 0.02, 0.02)));
  };
  for (double xi : {kXi, 0.05}) {
    auto vol = analyticVolume(kWorld, kH, xi, slabSdf);
    const PoseParams fast;
    const GripperModel g = panda();
    const GripperSamples s = sampleGripper(g, 0.08, kH);
    int on_axis = 0, found = 0, n = 0;
    for (double x : {-0.035, -0.02, 0.0, 0.03, 0.06, 0.09})
      for (double z : {0.03, 0.045, 0.06, 0.075})
        for (double yaw : {0.0, 0.35, 1.1, 1.5708}) {
          const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0),
              c(x + 0.0011, 0.001, z + 0.0013);  // off the voxel faces
          const Eigen::Vector3d p1 = c + 0.021 * d, p2 = c - 0.021 * d;
          const ResolvedPose a = resolveOnce(*vol, s, p1, p2, fast);
          const ResolvedPose b = resolveOnce(*vol, s, p1, p2, fast, exhaustive());
          EXPECT_EQ(a.found, b.found) << x << " " << z << " " << yaw;
          EXPECT_EQ(a.sum_value, b.sum_value);
          EXPECT_EQ(a.min_value, b.min_value);
          EXPECT_EQ(a.approach_angle_rad, b.approach_angle_rad);
          EXPECT_FALSE(b.rejected_on_axis);  // the exhaustive path scans every pose
          if (a.rejected_on_axis) {
            EXPECT_EQ(b.poses_free, 0);
            EXPECT_EQ(a.poses_tested, 19);
            ++on_axis;
          }
          // The value grid takes the same path.
          const PoseValueGrid grid(*vol, kWorld, fast);
          const ResolvedPose c2 = resolveOnce(grid, s, p1, p2, fast);
          EXPECT_EQ(c2.found, a.found);
          EXPECT_EQ(c2.sum_value, a.sum_value);
          EXPECT_EQ(c2.rejected_on_axis, a.rejected_on_axis);
          found += b.found;
          ++n;
        }
    EXPECT_GT(on_axis, 5);
    EXPECT_GT(found, 5);
    EXPECT_LT(on_axis + found, n);  // some pairs fail elsewhere (scan with hints)
  }
}

TEST(PoseResolution, EveryShortcutCombinationGivesTheExhaustiveWinner) {
  // Axis rejection, probe order and hints switched on and off one by one: the winner, its
  // sum (bit for bit: it is exact, whatever order the points are read in) and minimum never move.
  auto vol = analyticVolume(kWorld, kH, 0.05, sceneSdf);  // wide truncation: few poses read all ones
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  const PoseParams pp;
  int found = 0;
  for (int mask = 0; mask < 8; ++mask) {
    PoseTuning fast;
    fast.axis_rejection = mask & 1;
    fast.probe_order = mask & 2;
    fast.hints = mask & 4;
    for (double z : {0.031, 0.052, 0.071})
      for (double yaw : {0.0, 0.5, 1.2}) {
        const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0), c(0.0013, 0.0021, z);
        const ResolvedPose a = resolveOnce(tableScene(), s, c + 0.021 * d, c - 0.021 * d, pp, fast);
        const ResolvedPose b = resolveOnce(tableScene(), s, c + 0.021 * d, c - 0.021 * d, pp, exhaustive());
        const ResolvedPose a2 = resolveOnce(*vol, s, c + 0.021 * d, c - 0.021 * d, pp, fast);
        const ResolvedPose b2 = resolveOnce(*vol, s, c + 0.021 * d, c - 0.021 * d, pp, exhaustive());
        for (const auto& [x, y] : {std::pair{a, b}, std::pair{a2, b2}}) {
          EXPECT_EQ(x.found, y.found) << mask;
          EXPECT_EQ(x.sum_value, y.sum_value) << mask;
          EXPECT_EQ(x.min_value, y.min_value) << mask;
          EXPECT_EQ(x.approach_angle_rad, y.approach_angle_rad) << mask;
          found += y.found;
        }
      }
  }
  EXPECT_GT(found, 16);
}

TEST(PoseResolution, HintsCarriedFromPairToPairChangeNothing) {
  // One resolver per sample set over many pairs (as the planner does): it reads the points
  // that rejected earlier pairs first; every answer equals a fresh resolver's.
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH), small = sampleGripper(g, 0.05, kH);
  const PoseValueGrid grid(tableScene(), kWorld, PoseParams{});
  PoseResolver on_grid(grid, s, PoseParams{}), on_grid_small(grid, small, PoseParams{});
  PoseResolver on_volume(tableScene(), s, PoseParams{}), on_volume_small(tableScene(), small, PoseParams{});
  int found = 0, rejected = 0;
  for (double z : {0.024, 0.031, 0.052, 0.071, 0.079})
    for (double yaw : {0.0, 0.5, 1.2})
      for (const bool big : {true, false}) {
        const GripperSamples& samples = big ? s : small;
        const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0), c(0.0013, 0.0021, z);
        const Eigen::Vector3d p1 = c + 0.021 * d, p2 = c - 0.021 * d;
        const ResolvedPose a = (big ? on_grid : on_grid_small).resolve(p1, p2);
        const ResolvedPose b = resolveOnce(grid, samples, p1, p2, PoseParams{});
        EXPECT_EQ(a.found, b.found);
        EXPECT_EQ(a.sum_value, b.sum_value);
        EXPECT_EQ(a.min_value, b.min_value);
        EXPECT_EQ(a.approach_angle_rad, b.approach_angle_rad);
        const ResolvedPose v = (big ? on_volume : on_volume_small).resolve(p1, p2);
        EXPECT_EQ(v.found, b.found);
        EXPECT_EQ(v.sum_value, b.sum_value);
        found += b.found;
        rejected += !b.found;
      }
  EXPECT_GT(found, 5);
  EXPECT_GT(rejected, 2);
}

TEST(PoseResolution, GridWithAnotherRuleIsRefused) {
  const GripperSamples s = sampleGripper(panda(), 0.08, kH);
  const PoseValueGrid grid(tableScene(), kWorld, PoseParams{});
  PoseParams other;
  other.min_weight = 2.0;
  EXPECT_THROW(PoseResolver(grid, s, other), UsageError);
  other = PoseParams{};
  other.max_occupied_probability = 1.5;
  EXPECT_THROW(PoseResolver(tableScene(), s, other), UsageError);
}
