// The planner's lazy checks (issue 14, speed): a candidate within the NMS thresholds of an
// accepted grasp it cannot outrank is not checked further, and the expensive checks run
// only on the ranked survivors. The grasps returned (poses, P_fc, order, every check) must
// be those of the eager reference (ExecutionParams::eager_checks: every check on every
// resolved candidate), and the lazy path must actually skip work (else the test proves
// nothing).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gripper_heights.hpp"
#include "panda_reach.hpp"
#include "planner_test_scenes.hpp"
#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/grasp/planner.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using grasp_test::FusedScene;

namespace {

const Eigen::AlignedBox3d kTarget(Eigen::Vector3d(-0.1, -0.1, 0.005),
                                  Eigen::Vector3d(0.1, 0.1, 0.2));  // below the roof

GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

// Two objects on the table, a 4 x 6 x 8 cm box and a cylinder next to it, under a roof
// at z = 0.22 m over half of the scene (so that the approach sweep and the lift remove
// some of the ranked candidates).
const FusedScene& twoObjectsUnderARoof() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min({p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}),
                     grasp_test::cylinderSdf(p, {0.075, 0.0, 0.0}, 0.02, 0.12),
                     grasp_test::boxSdf(p, {0.07, 0, 0.225}, {0.07, 0.14, 0.005})});
  });
  return s;
}
const FusedScene& twoObjects() {
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min({p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}),
                     grasp_test::cylinderSdf(p, {0.075, 0.0, 0.0}, 0.02, 0.12)});
  });
  return s;
}

// The narrow box rendered from two rings of 12 views and fused noise-free: P_fc varies
// from pair to pair (the analytic scenes' voxels all have W = 1000, their P_fc tie).
const FusedScene& fusedNarrowBox() {
  static const FusedScene s = [] {
    Transform T = Transform::Identity();
    T.translation() = Eigen::Vector3d(0, 0, 0.04);
    return grasp_test::fuseObject(geometry::makeBox({0.04, 0.06, 0.08}), T);
  }();
  return s;
}

struct PlanRun {
  GraspResult r;
  size_t checked = 0;  // candidates that reached the execution checks
};

PlanRun plan(const FusedScene& s, GraspParams p, bool eager, const Reachability* reach = nullptr) {
  p.execution.eager_checks = eager;
  StageTimer timer;
  PlanRun run;
  run.r = planGrasps(s.volume(), s.params, kTarget, panda(), grasp_test::coarseLut(), p, reach, &timer);
  run.checked = timer.samples("execution").size();
  return run;
}

// Every reported field of every grasp, in order.
std::string grasps(const GraspResult& r) { return toJson(r).at("grasps").dump(); }

// `skips`: the result holds --top feasible grasps, so the skipped candidates are never
// checked (with fewer, they are checked at the end to list the infeasible ones).
void expectSameAsEager(const FusedScene& s, const GraspParams& p, const Reachability* reach = nullptr,
                       bool skips = true) {
  const PlanRun lazy = plan(s, p, false, reach), eager = plan(s, p, true, reach);
  ASSERT_FALSE(eager.r.grasps.empty());
  EXPECT_EQ(grasps(lazy.r), grasps(eager.r));
  EXPECT_EQ(lazy.r.pairs_resolved, eager.r.pairs_resolved);
  EXPECT_EQ(lazy.r.collision_free, eager.r.collision_free);
  // The lazy path skipped the checks of some candidates.
  if (skips) {
    EXPECT_LT(lazy.checked, eager.checked);
  } else {
    EXPECT_LE(lazy.checked, eager.checked);
  }
}

}  // namespace

TEST(PlannerLazy, SameGraspsAsEveryCheckOnEveryCandidate) {
  GraspParams p;
  p.max_grasps = 10;
  p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
  expectSameAsEager(twoObjectsUnderARoof(), p);
  expectSameAsEager(twoObjects(), p);
  // Without the plane, and with two finger depths.
  GraspParams q;
  q.execution.standoffs_m = {0.0, -0.008};
  expectSameAsEager(twoObjects(), q);
}

TEST(PlannerLazy, SameGraspsWhenInfeasibleOnesFillTheList) {
  // More grasps asked for than there are distinct feasible ones among the pairs resolved:
  // the list ends with infeasible grasps, which the lazy path must check after all.
  GraspParams p;
  p.max_grasps = 400;
  p.max_pairs_resolved = 300;
  p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
  const PlanRun eager = plan(twoObjectsUnderARoof(), p, true);
  size_t infeasible = 0;
  for (const Grasp& g : eager.r.grasps) infeasible += g.feasible ? 0 : 1;
  ASSERT_GT(infeasible, 0u);
  expectSameAsEager(twoObjectsUnderARoof(), p, nullptr, false);
}

TEST(PlannerLazy, SameGraspsWithTheRobot) {
  Reachability reach = grasp_test::pandaReach(0.05);
  GraspParams p;
  p.max_grasps = 10;
  p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
  expectSameAsEager(twoObjects(), p, &reach);
}

TEST(PlannerLazy, SameGraspsWithAPlaneThroughTheHandsAndLittleRoom) {
  // A plane through the hands' lowest points and the wrist check, with room for infeasible
  // grasps in the list (400) and with less room than candidates (25): the end-of-list check
  // of the skipped candidates (best first, stopping once the room is full) must list what
  // the eager reference lists. (Whether a skipped candidate fails a check here depends on
  // the scene; SkippedCandidateThatFailsAPlaneIsListed builds one that does.)
  for (const double z : {0.0, 0.02, 0.04})
    for (const int top : {400, 25}) {
      GraspParams p;
      p.max_grasps = top;
      p.max_pairs_resolved = 300;
      p.execution.check_wrist = true;
      p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), z};
      SCOPED_TRACE("plane z " + std::to_string(z) + ", top " + std::to_string(top));
      expectSameAsEager(twoObjects(), p, nullptr, false);
    }
}

TEST(PlannerLazy, SkippedCandidateThatFailsAPlaneIsListed) {
  // The end-of-list re-check must list a lazily skipped candidate that fails a check. Built
  // from the planner's own candidates: without non-maximum suppression and without a plane,
  // and without the wrist, take a feasible grasp f and a lower-ranked feasible g within the
  // NMS thresholds of f whose hand reaches lower than everything f checks against the plane
  // (its hand at the opening and at the width; the lift only raises them); a plane
  // between the two lets f pass and makes g fail. With NMS on, the lazy planner skips g
  // (covered by f, which it cannot outrank) and must check it at the end to list it as the
  // eager reference does; without that branch g is missing and the JSON differs.
  const GripperModel m = panda();
  GraspParams all;
  all.max_grasps = 400;
  all.max_pairs_resolved = 400;
  all.pairs.p_threshold = 0.0;        // every pair (the noise-free fusion's P_fc is below 0.85)
  all.execution.nms_distance_m = 0;   // every candidate listed
  all.execution.check_wrist = false;  // the plane then decides by the hands alone
  const PlanRun every = plan(fusedNarrowBox(), all, true);
  GraspParams nms = all;
  nms.execution.nms_distance_m = GraspParams{}.execution.nms_distance_m;
  auto similar = [&](const Grasp& a, const Grasp& b) {
    if ((a.T_W_tcp.translation() - b.T_W_tcp.translation()).norm() >= nms.execution.nms_distance_m) return false;
    const Eigen::Matrix3d R = a.T_W_tcp.linear().transpose() * b.T_W_tcp.linear();
    const Eigen::Matrix3d Rs = R * Eigen::Vector3d(-1, -1, 1).asDiagonal();
    return std::min(Eigen::AngleAxisd(R).angle(), Eigen::AngleAxisd(Rs).angle()) < nms.execution.nms_angle_rad;
  };
  auto fLowest = [&](const Grasp& f) {
    return std::min(grasp_test::lowestCorner(m.boxesAt(f.opening_m), f.T_W_tcp),
                    grasp_test::lowestCorner(m.boxesAt(f.width_m), f.T_W_tcp));
  };
  // g ranks strictly below f by score, so f is resolved and accepted before g (the loop
  // goes by score; equal scores go by pair index, not by the eq 109 sum).
  auto below = [](const Grasp& g, const Grasp& f) { return g.score < f.score; };
  const std::vector<Grasp>& c = every.r.grasps;
  int tried = 0;
  bool listed = false;
  for (size_t i = 0; i < c.size() && !listed && tried < 12; ++i)
    for (size_t j = i + 1; j < c.size() && !listed && tried < 12; ++j) {
      const Grasp &f = c[i], &g = c[j];
      if (!f.feasible || !g.feasible || !below(g, f) || !similar(f, g)) continue;
      const double g_hand = grasp_test::lowestCorner(m.boxesAt(g.opening_m), g.T_W_tcp);
      if (!(g_hand < fLowest(f) - 0.001)) continue;
      ++tried;
      GraspParams p = nms;
      p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.5 * (g_hand + fLowest(f))};
      const PlanRun lazy = plan(fusedNarrowBox(), p, false), eager = plan(fusedNarrowBox(), p, true);
      ASSERT_EQ(grasps(lazy.r), grasps(eager.r));
      // The scene is built when the eager list holds an infeasible grasp (removed by the
      // plane) that a listed feasible grasp it cannot outrank covers: the lazy planner
      // skipped it.
      for (const Grasp& x : eager.r.grasps) {
        if (x.feasible || !x.checks.support_plane || *x.checks.support_plane) continue;
        for (const Grasp& y : eager.r.grasps)
          if (y.feasible && below(x, y) && similar(y, x)) listed = true;
      }
    }
  EXPECT_TRUE(listed) << "no skipped candidate that fails the plane among " << tried << " tries";
}
