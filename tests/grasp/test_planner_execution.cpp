// The planner's checks beyond eq 108 at the grasp pose (issue 14): the approach sweep, the
// support plane, the non-maximum suppression and the finger depths. Each test shows the
// check removing what it must, and that without it the offending grasp is reported (so
// the test fails if the check is a no-op).
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gripper_heights.hpp"
#include "planner_test_scenes.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using grasp_test::FusedScene;
using grasp_test::lowestCorner;

namespace {

const Eigen::AlignedBox3d kTarget(Eigen::Vector3d(-0.1, -0.1, 0.005), Eigen::Vector3d(0.1, 0.1, 0.2));

GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

const stats::FcLut& lut() { return grasp_test::coarseLut(); }

GraspResult plan(const FusedScene& s, const GraspParams& p) {
  return planGrasps(s.volume(), s.params, kTarget, panda(), lut(), p);
}

// Highest and lowest world z of the hand's volume points at pose T and opening.
std::pair<double, double> zRange(const Eigen::Isometry3d& T, double opening, double spacing) {
  double lo = 1e9, hi = -1e9;
  for (const Eigen::Vector3d& p : panda().volumePoints(opening, spacing)) {
    lo = std::min(lo, (T * p).z());
    hi = std::max(hi, (T * p).z());
  }
  return {lo, hi};
}

// The 4 x 6 x 8 cm box on the table with a 1 cm roof at z = 0.25 .. 0.26 m over it: the
// hand fits under the roof at the grasp (its top is 0.16 m behind the TCP, the TCP at most
// at the box top), but the sweep from a pre-grasp pose 0.1 m up the approach of a steep
// grasp crosses the roof. Side grasps approach under it.
constexpr double kRoofBottom = 0.25;
const FusedScene& boxUnderRoof() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min({p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}),
                     grasp_test::boxSdf(p, {0, 0, kRoofBottom + 0.005}, {0.14, 0.14, 0.005})});
  });
  return s;
}

// The box floating: no table in the volume (the space below z = 0 reads free), so only
// the support plane check keeps the hand above z = 0.
const FusedScene& boxWithoutTable() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04});
  });
  return s;
}

const FusedScene& narrowBox() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}));
  });
  return s;
}

// A rim: a 6 mm wall, 12 cm long, 6 cm high on the table. Grasped across its thickness
// from above, the palm meets the rim's top edge when the contacts lie deeper than the
// fingers reach; a shallower finger depth frees those pairs.
const FusedScene& rim() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.03}, {0.003, 0.06, 0.03}));
  });
  return s;
}

}  // namespace

TEST(PlannerExecution, ApproachSweepRejectsPreGraspsThroughTheRoof) {
  GraspParams on;
  on.max_grasps = 10;
  on.execution.alternative_poses = 19;  // every other pose of the half circle
  on.execution.check_lift = false;      // the roof would block the lift of steep grasps too
  // The wrist at the pre-grasp pose is in the roof as well (it sits 0.10-0.16 m behind
  // the TCP): switched off so that the sweep alone is tested.
  on.execution.check_wrist = false;
  GraspParams off = on;
  off.execution.check_approach = false;
  const double h = boxUnderRoof().params.voxel_size_m;
  const GraspResult without = plan(boxUnderRoof(), off);
  ASSERT_FALSE(without.grasps.empty());
  // Without the sweep the top grasps (approach straight down) are reported although their
  // pre-grasp pose is inside the roof.
  int through = 0;
  for (const Grasp& g : without.grasps) {
    double inside = 1e9;
    for (const Eigen::Vector3d& q : panda().volumePoints(0.08, h))
      inside =
          std::min(inside, grasp_test::boxSdf(g.T_W_pregrasp * q, {0, 0, kRoofBottom + 0.005}, {0.14, 0.14, 0.005}));
    through += inside < -h ? 1 : 0;
  }
  EXPECT_GT(through, 0);
  const GraspResult with = plan(boxUnderRoof(), on);
  ASSERT_FALSE(with.grasps.empty()) << toJson(with).at("stats").dump();
  // Pairs whose eq 109 winner fails the sweep fall back to their best pose that passes it
  // (or are removed by it): none of the reported feasible grasps goes through the roof.
  int feasible = 0;
  for (const Grasp& g : with.grasps) {
    if (!g.feasible) {  // listed after the feasible ones, with the failed check named
      EXPECT_FALSE(g.checks.all());
      continue;
    }
    ++feasible;
    ASSERT_TRUE(g.checks.approach);
    EXPECT_TRUE(*g.checks.approach);
    // Every position between pre-grasp and grasp keeps the hand out of the roof (its
    // signed distance, up to a voxel).
    for (double t = 0; t <= 1.0; t += 0.05) {
      const Eigen::Isometry3d T = g.T_W_tcp * Eigen::Translation3d(0, 0, -t * g.approach_distance_m);
      double inside = 1e9;
      for (const Eigen::Vector3d& q : panda().volumePoints(0.08, h))
        inside = std::min(inside, grasp_test::boxSdf(T * q, {0, 0, kRoofBottom + 0.005}, {0.14, 0.14, 0.005}));
      EXPECT_GT(inside, -h) << t;
    }
    EXPECT_TRUE(g.T_W_pregrasp.isApprox(g.T_W_tcp * Eigen::Translation3d(0, 0, -0.1), 1e-12));
  }
  EXPECT_GT(feasible, 0);
}

TEST(PlannerExecution, SupportPlaneKeepsTheHandAboveThePlane) {
  GraspParams off;
  off.max_grasps = 20;
  const double h = boxWithoutTable().params.voxel_size_m;
  const GraspResult without = plan(boxWithoutTable(), off);
  ASSERT_GE(without.grasps.size(), 5u);
  // A plane between the lowest and the highest hand bottom of the unchecked grasps: some
  // of them reach below it.
  double lo = 1e9, hi = -1e9;
  for (const Grasp& g : without.grasps) {
    lo = std::min(lo, zRange(g.T_W_tcp, 0.08, h).first);
    hi = std::max(hi, zRange(g.T_W_tcp, 0.08, h).first);
  }
  ASSERT_LT(lo + 2 * h, hi);
  const double plane = 0.5 * (lo + hi);
  GraspParams on = off;
  on.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), plane};
  const GraspResult with = plan(boxWithoutTable(), on);
  ASSERT_FALSE(with.grasps.empty());
  EXPECT_GT(with.removed.count("support_plane"), 0u);
  int feasible = 0;
  for (const Grasp& g : with.grasps) {
    ASSERT_TRUE(g.checks.support_plane);
    if (!g.feasible) continue;
    ++feasible;
    // The boxes' corners are above the plane, so every volume point is.
    EXPECT_GE(zRange(g.T_W_tcp, 0.08, h).first, plane);
  }
  EXPECT_GT(feasible, 0);
  // Switched off: the plane is ignored again.
  on.execution.check_support_plane = false;
  EXPECT_EQ(toJson(plan(boxWithoutTable(), on)).at("grasps").dump(), toJson(without).at("grasps").dump());
}

namespace {
// The wrist's lowest point over the pre-grasp pose (0.1 m back along the approach) and the
// grasp (the lift only raises it).
double wristLowest(const Grasp& g) {
  const GripperModel m = panda();
  return std::min(lowestCorner(m.wrist, g.T_W_tcp),
                  lowestCorner(m.wrist, g.T_W_tcp * Eigen::Translation3d(0, 0, -0.10)));
}
}  // namespace

TEST(PlannerExecution, WristBoxesClearTheSupportPlane) {
  // A near-horizontal approach: the wrist box (x +-0.045 m) reaches 5 mm lower than the
  // hand (x +-0.04 m). A plane 1 mm below such a grasp's hand lets the hand pass and the
  // wrist not.
  GraspParams off;
  off.max_grasps = 20;
  off.execution.check_wrist = false;
  const GraspResult without = plan(boxWithoutTable(), off);
  const GripperModel m = panda();
  const Grasp* low = nullptr;
  for (const Grasp& g : without.grasps)
    if (g.feasible && wristLowest(g) < lowestCorner(m.boxesAt(g.opening_m), g.T_W_tcp) - 0.003) low = &g;
  ASSERT_NE(low, nullptr) << "no grasp whose wrist reaches below its hand";
  const double plane = lowestCorner(m.boxesAt(low->opening_m), low->T_W_tcp) - 0.001;
  GraspParams on = off;
  on.execution.check_wrist = true;
  on.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), plane};
  const GraspResult with = plan(boxWithoutTable(), on);
  EXPECT_GT(with.removed.count("wrist"), 0u);
  for (const Grasp& g : with.grasps) {
    if (!g.feasible) continue;
    ASSERT_TRUE(g.checks.wrist);
    EXPECT_TRUE(*g.checks.wrist);
    EXPECT_GE(wristLowest(g), plane - 1e-9);
    EXPECT_FALSE(g.T_W_tcp.isApprox(low->T_W_tcp, 1e-12)) << "the grasp whose wrist crosses the plane was kept";
  }
  // Switched off: nothing is removed for the wrist, and no grasp reports the check.
  on.execution.check_wrist = false;
  const GraspResult again = plan(boxWithoutTable(), on);
  EXPECT_EQ(again.removed.count("wrist"), 0u);
  for (const Grasp& g : again.grasps) EXPECT_FALSE(g.checks.wrist);
}

TEST(PlannerExecution, NonMaximumSuppressionReturnsDistinctGrasps) {
  GraspParams p;
  p.max_grasps = 10;
  p.execution.nms_distance_m = 0.0;  // off
  const GraspResult all = plan(narrowBox(), p);
  auto neighbours = [](const GraspResult& r, double d, double a) {
    int n = 0;
    for (size_t i = 0; i < r.grasps.size(); ++i)
      for (size_t j = i + 1; j < r.grasps.size(); ++j) {
        const Grasp& x = r.grasps[i];
        const Grasp& y = r.grasps[j];
        const Eigen::Matrix3d R = x.T_W_tcp.linear().transpose() * y.T_W_tcp.linear();
        const double ang = std::min(Eigen::AngleAxisd(R).angle(),
                                    Eigen::AngleAxisd(R * Eigen::Vector3d(-1, -1, 1).asDiagonal()).angle());
        if ((x.T_W_tcp.translation() - y.T_W_tcp.translation()).norm() < d && ang < a) ++n;
      }
    return n;
  };
  const double d = 0.01, a = 15 * M_PI / 180;
  ASSERT_EQ(all.grasps.size(), 10u);
  EXPECT_GT(neighbours(all, d, a), 0);  // the top ten of the bare ranking are neighbours
  GraspParams nms = p;
  nms.execution.nms_distance_m = d;
  nms.execution.nms_angle_rad = a;
  const GraspResult distinct = plan(narrowBox(), nms);
  ASSERT_EQ(distinct.grasps.size(), 10u);
  EXPECT_EQ(neighbours(distinct, d, a), 0);
  EXPECT_GT(distinct.suppressed, 0u);
  // The defaults are these thresholds.
  EXPECT_EQ(GraspParams{}.execution.nms_distance_m, d);
  EXPECT_NEAR(GraspParams{}.execution.nms_angle_rad, a, 1e-15);
}

TEST(PlannerExecution, ShallowerFingerDepthFreesRimGrasps) {
  GraspParams one;
  one.max_grasps = 100000;  // resolve the same 400 pairs in both runs
  one.max_pairs_resolved = 400;
  GraspParams depths = one;
  depths.execution.standoffs_m = {0.0, -0.008};
  const GraspResult a = plan(rim(), one), b = plan(rim(), depths);
  ASSERT_EQ(a.pairs_resolved, b.pairs_resolved);
  EXPECT_GE(b.collision_free, a.collision_free);
  EXPECT_GT(b.collision_free, a.collision_free);  // some pairs are free only at the shallower depth
  const GripperSamples s = sampleGripper(panda(), 0.08, rim().params.voxel_size_m);
  int shallow = 0;
  for (const Grasp& g : b.grasps) {
    EXPECT_GT(PoseResolver(rim().volume(), s, PoseParams{}).evaluate(g.T_W_tcp).min_value,
              0.0);  // the reported pose (with its depth) is free
    if (g.standoff_m == -0.008) {
      ++shallow;
      // The contacts lie in front of the moved TCP, on the pads (z within the tip box).
      const Eigen::Vector3d mid = g.T_W_tcp.inverse() * (0.5 * (g.contact[0] + g.contact[1]));
      EXPECT_NEAR(mid.z(), 0.008, 1e-9);
    }
  }
  (void)shallow;
  GraspParams none = one;
  none.execution.standoffs_m.clear();
  EXPECT_THROW(plan(rim(), none), UsageError);
}

TEST(PlannerExecution, EmptyResultSaysWhy) {
  GraspParams p;
  p.pairs.max_width_m = 0.002;  // no pair of the 4 x 6 cm box fits: nothing passes
  const GraspResult r = plan(narrowBox(), p);
  ASSERT_EQ(r.pairs, 0u);
  EXPECT_TRUE(r.grasps.empty());
  const std::string why = r.emptyReason();
  EXPECT_NE(why.find("P_thr"), std::string::npos) << why;
  EXPECT_NE(why.find("best P_fc"), std::string::npos) << why;
  EXPECT_EQ(toJson(r).at("reason").get<std::string>(), why);
  EXPECT_TRUE(toJson(plan(narrowBox(), GraspParams{})).at("reason").is_null());
  // Every approach blocked: the reason names eq 108 as what removed the best candidate.
  auto vol = grasp_test::copyVolume(narrowBox().volume());
  grasp_test::markUnknown(*vol,
                          Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, 0.085), Eigen::Vector3d(0.2, 0.2, 0.3)));
  grasp_test::markUnknown(*vol,
                          Eigen::AlignedBox3d(Eigen::Vector3d(0.03, -0.2, 0.003), Eigen::Vector3d(0.2, 0.2, 0.3)));
  grasp_test::markUnknown(*vol,
                          Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, 0.003), Eigen::Vector3d(-0.03, 0.2, 0.3)));
  grasp_test::markUnknown(*vol,
                          Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, 0.04, 0.003), Eigen::Vector3d(0.2, 0.2, 0.3)));
  grasp_test::markUnknown(*vol,
                          Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, 0.003), Eigen::Vector3d(0.2, -0.04, 0.3)));
  const GraspResult blocked = planGrasps(*vol, narrowBox().params, kTarget, panda(), lut(), GraspParams{});
  ASSERT_GT(blocked.pairs, 0u);
  ASSERT_TRUE(blocked.grasps.empty());
  EXPECT_EQ(blocked.first_removal, "eq108");
  EXPECT_EQ(blocked.removed.at("eq108"), blocked.pairs_resolved);
  EXPECT_NE(blocked.emptyReason().find("eq108"), std::string::npos) << blocked.emptyReason();
}

namespace {

// The box under an overhanging slab at z = 0.15 .. 0.16 m: side grasps fit under it and
// approach under it, but lifting the hand 10 cm after closing runs into it. The target box
// ends below the slab (the slab is environment, not object).
constexpr double kOverhangBottom = 0.15;
const Eigen::AlignedBox3d kLowTarget(Eigen::Vector3d(-0.1, -0.1, 0.005), Eigen::Vector3d(0.1, 0.1, 0.1));
double overhangSdf(const Eigen::Vector3d& p) {
  return grasp_test::boxSdf(p, {0, 0, kOverhangBottom + 0.005}, {0.14, 0.14, 0.005});
}
const FusedScene& boxUnderOverhang() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min({p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}), overhangSdf(p)});
  });
  return s;
}

// Deepest penetration (most negative signed distance) of the hand, fingers at `opening`,
// into the overhang along the lift from T up by `lift_m` (steps of 5 mm).
double liftPenetration(const Eigen::Isometry3d& T, double opening, double lift_m, double spacing) {
  double inside = 1e9;
  for (double t = 0; t <= lift_m + 1e-12; t += 0.005)
    for (const Eigen::Vector3d& q : panda().volumePoints(opening, spacing))
      inside = std::min(inside, overhangSdf(Eigen::Translation3d(0, 0, t) * (T * q)));
  return inside;
}

}  // namespace

TEST(PlannerExecution, LiftIsBlockedByAnOverhang) {
  GraspParams off;
  off.max_grasps = 10;
  off.execution.check_lift = false;
  // The wrist's lift sweep also runs into the slab (a side grasp's wrist is at the hand's
  // height): switched off so that the hand's lift alone is tested.
  off.execution.check_wrist = false;
  const double h = boxUnderOverhang().params.voxel_size_m;
  auto planLow = [&](const FusedScene& s, const GraspParams& p) {
    return planGrasps(s.volume(), s.params, kLowTarget, panda(), lut(), p);
  };
  const GraspResult without = planLow(boxUnderOverhang(), off);
  int blocked = 0;
  for (const Grasp& g : without.grasps)
    if (g.feasible) blocked += liftPenetration(g.T_W_tcp, g.width_m, 0.10, h) < -h ? 1 : 0;
  ASSERT_GT(blocked, 0) << "no reported grasp lifts into the overhang: the test shows nothing";
  GraspParams on = off;
  on.execution.check_lift = true;
  EXPECT_EQ(on.execution.lift_distance_m, 0.10);  // the default
  const GraspResult with = planLow(boxUnderOverhang(), on);
  EXPECT_GT(with.removed.count("lift"), 0u);
  for (const Grasp& g : with.grasps) {
    if (!g.feasible) continue;
    ASSERT_TRUE(g.checks.lift);
    EXPECT_GT(liftPenetration(g.T_W_tcp, g.width_m, 0.10, h), -h);
  }
  // A shorter lift stays under the slab more often: fewer removals.
  GraspParams shorter = on;
  shorter.execution.lift_distance_m = 0.01;
  EXPECT_LT(planLow(boxUnderOverhang(), shorter).removed["lift"], with.removed.at("lift"));
  // Without an overhang nothing blocks the lift: the object (inside the target box) moves
  // with the hand and the table is below it, so the check changes no grasp.
  const GraspResult free_off = planLow(narrowBox(), off), free_on = planLow(narrowBox(), on);
  ASSERT_FALSE(free_on.grasps.empty());
  EXPECT_EQ(free_on.removed.count("lift"), 0u);
  ASSERT_EQ(free_on.grasps.size(), free_off.grasps.size());
  for (size_t i = 0; i < free_on.grasps.size(); ++i) {
    EXPECT_TRUE(free_on.grasps[i].T_W_tcp.isApprox(free_off.grasps[i].T_W_tcp, 0.0)) << i;
    EXPECT_EQ(free_on.grasps[i].contact_index[0], free_off.grasps[i].contact_index[0]) << i;
    EXPECT_EQ(free_on.grasps[i].feasible, free_off.grasps[i].feasible) << i;
    if (free_on.grasps[i].feasible) {
      EXPECT_EQ(free_on.grasps[i].checks.lift, std::optional<bool>(true)) << i;
    }
    EXPECT_FALSE(free_off.grasps[i].checks.lift.has_value()) << i;
  }
}
