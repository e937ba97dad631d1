// The whole planner on noise-free synthetic fusion at the simulation settings (Table 9):
// analytic meshes rendered from a ring of views, fused with the proposed variant, then
// planned. The expectations are the issue's: parallel faces of a narrow box, nothing
// across a side wider than the opening, a cylinder across its diameter, no grasp through
// the table, unknown space blocks poses, JSON and determinism; and reachability.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gripper_heights.hpp"
#include "panda_reach.hpp"
#include "planner_test_scenes.hpp"
#include "pose_test_support.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/robot/kinematics.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using grasp_test::FusedScene;
using grasp_test::fuseObject;

namespace {

const Eigen::AlignedBox3d kTarget(Eigen::Vector3d(-0.1, -0.1, 0.005), Eigen::Vector3d(0.1, 0.1, 0.2));

GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

const stats::FcLut& lut() { return grasp_test::coarseLut(); }

Transform standing(double height) {
  Transform T = Transform::Identity();
  T.translation() = Eigen::Vector3d(0, 0, height / 2);
  return T;
}

// Analytic volumes (every voxel measured at W = 1000) for the geometric expectations.
const FusedScene& narrowBox() {  // 4 x 6 x 8 cm: both horizontal widths fit the 8 cm opening
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}));
  });
  return s;
}
const FusedScene& wideBox() {  // 5 x 12 cm: only the 5 cm side fits
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.025, 0.06, 0.04}));
  });
  return s;
}
const FusedScene& cylinder() {  // radius 2.5 cm, 10 cm tall
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min(p.z(), grasp_test::cylinderSdf(p, {0, 0, 0}, 0.025, 0.10));
  });
  return s;
}
const FusedScene& flatBox() {  // 6 x 6 x 2 cm: from the side the palm would hit the table
  static const FusedScene s = grasp_test::analyticScene([](const Eigen::Vector3d& p) {
    return std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.01}, {0.03, 0.03, 0.01}));
  });
  return s;
}
// The narrow box rendered from two rings of 12 views and fused noise-free with the
// proposed variant at the simulation settings.
const FusedScene& fusedNarrowBox() {
  static const TriangleMesh m = geometry::makeBox({0.04, 0.06, 0.08});
  static const FusedScene s = fuseObject(m, standing(0.08));
  return s;
}

GraspResult plan(const FusedScene& s, GraspParams p = {}, const Reachability* reach = nullptr) {
  return planGrasps(s.volume(), s.params, kTarget, panda(), lut(), p, reach);
}

double axisAlignment(const Grasp& g, const Eigen::Vector3d& dir) {
  return std::abs((g.contact[0] - g.contact[1]).normalized().dot(dir));
}

// Lowest point of the gripper volume at the grasp (world z).
double lowestGripperPoint(const Grasp& g, double spacing) {
  double z = 1e9;
  for (const Eigen::Vector3d& p : panda().volumePoints(0.08, spacing)) z = std::min(z, (g.T_W_tcp * p).z());
  return z;
}

}  // namespace

TEST(Planner, NarrowBoxGetsParallelFaceGraspsWithHighPfc) {
  GraspParams p;
  p.max_grasps = 20;
  const GraspResult r = plan(narrowBox(), p);
  ASSERT_GE(r.grasps.size(), 5u) << toJson(r).dump();
  EXPECT_GT(r.pairs, 0u);
  const double h = narrowBox().params.voxel_size_m;
  size_t feasible = 0;
  for (const Grasp& g : r.grasps) {
    if (!g.feasible) {
      // Only the wrist removes grasps here, and rightly: a side grasp whose hand (x +-0.04 m
      // about the approach axis) passes just above the table has its wrist (link7, x
      // +-0.045 m) below the table's first occupied voxel centres (z = -h/2), computed from
      // the wrist box's corners at the grasp.
      ASSERT_TRUE(g.checks.wrist) << toJson(g).dump();
      EXPECT_FALSE(*g.checks.wrist);
      EXPECT_TRUE(g.checks.hand_free && g.checks.approach.value_or(false) && g.checks.lift.value_or(false));
      EXPECT_LT(grasp_test::lowestCorner(panda().wrist, g.T_W_tcp), -0.5 * narrowBox().params.voxel_size_m)
          << toJson(g).dump();
      continue;
    }
    ++feasible;
    ASSERT_TRUE(g.p_fc);
    EXPECT_GT(*g.p_fc, 0.85);
    // Across one of the two face pairs (x: 4 cm, y: 6 cm), never corner to corner.
    const double ax = axisAlignment(g, Eigen::Vector3d::UnitX()), ay = axisAlignment(g, Eigen::Vector3d::UnitY());
    EXPECT_GT(std::max(ax, ay), std::cos(15 * M_PI / 180)) << toJson(g).dump();
    EXPECT_LT(g.normal[0].dot(g.normal[1]), -std::cos(20 * M_PI / 180));
    const double face = ax > ay ? 0.04 : 0.06;
    EXPECT_NEAR(g.width_m, face, 2 * h);
    EXPECT_GT(g.clearance_m, 0.0);
  }
  EXPECT_GE(feasible, 5u);
  // Ranked feasible first, then by P_fc, then by the eq 109 sum.
  for (size_t i = 1; i < r.grasps.size(); ++i) {
    EXPECT_GE(r.grasps[i - 1].feasible, r.grasps[i].feasible);
    if (r.grasps[i - 1].feasible != r.grasps[i].feasible) continue;
    EXPECT_GE(r.grasps[i - 1].score, r.grasps[i].score);
    if (r.grasps[i - 1].score == r.grasps[i].score) {
      EXPECT_GE(r.grasps[i - 1].tsdf_sum, r.grasps[i].tsdf_sum);
    }
  }
  EXPECT_DOUBLE_EQ(r.grasps[0].p_fc.value(), r.best_p_fc);
}

TEST(Planner, WideBoxHasNoGraspAcrossItsWideSide) {
  GraspParams p;
  p.max_grasps = 20;
  const GraspResult r = plan(wideBox(), p);
  ASSERT_GE(r.grasps.size(), 3u);
  for (const Grasp& g : r.grasps) {
    EXPECT_LT(axisAlignment(g, Eigen::Vector3d::UnitY()), 0.5) << toJson(g).dump();
    EXPECT_GT(axisAlignment(g, Eigen::Vector3d::UnitX()), std::cos(15 * M_PI / 180));
    EXPECT_LE(g.width_m, 0.08);
  }
}

TEST(Planner, CylinderIsGraspedAcrossItsDiameter) {
  GraspParams p;
  p.max_grasps = 20;
  const GraspResult r = plan(cylinder(), p);
  ASSERT_GE(r.grasps.size(), 3u);
  const double h = cylinder().params.voxel_size_m;
  for (const Grasp& g : r.grasps) {
    // Across the diameter: a chord whose normals lie within about 20 deg of it (inside the
    // 25 deg friction cone with the gradient's spread) passes within r sin 20 deg of the
    // axis and is at least 2 r cos 20 deg long.
    EXPECT_LE(g.width_m, 0.05 + 2 * h) << toJson(g).dump();
    EXPECT_GE(g.width_m, 0.05 * std::cos(20 * M_PI / 180) - h);
    const Eigen::Vector3d mid = 0.5 * (g.contact[0] + g.contact[1]);
    EXPECT_LT(mid.head<2>().norm(), 0.025 * std::sin(20 * M_PI / 180) + h);
    EXPECT_LT(std::abs((g.contact[0] - g.contact[1]).normalized().z()), std::sin(15 * M_PI / 180));
  }
}

TEST(Planner, GraspsThroughTheTableAreRejected) {
  GraspParams p;
  p.max_grasps = 20;
  const GraspResult r = plan(flatBox(), p);
  ASSERT_GE(r.grasps.size(), 1u);
  EXPECT_LT(r.collision_free, r.pairs_resolved);  // some pairs had no free approach
  const double h = flatBox().params.voxel_size_m;
  for (const Grasp& g : r.grasps) {
    // 1 cm above the table a sideways palm (+-4 cm) would cut into it: only steep
    // approaches remain, and no gripper point lies more than a voxel under the table top.
    EXPECT_LT(g.T_W_tcp.linear().col(2).z(), -std::sin(30 * M_PI / 180)) << toJson(g).dump();
    EXPECT_GT(lowestGripperPoint(g, h), -h);
  }
}

TEST(Planner, UnknownSpaceBlocksPoses) {
  const FusedScene& s = narrowBox();
  // The same volume with everything unknown beyond 1.5 cm from the box's sides and 1 cm
  // above its top (never observed): the contacts and pairs stay, but the fingers (at
  // +-4 cm when open) and the palm always need some of that space.
  auto vol = grasp_test::copyVolume(s.volume());
  const double zt = 0.003, top = 0.3;
  for (const Eigen::AlignedBox3d& b :
       {Eigen::AlignedBox3d(Eigen::Vector3d(0.035, -0.2, zt), Eigen::Vector3d(0.2, 0.2, top)),
        Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, zt), Eigen::Vector3d(-0.035, 0.2, top)),
        Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, 0.045, zt), Eigen::Vector3d(0.2, 0.2, top)),
        Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, zt), Eigen::Vector3d(0.2, -0.045, top)),
        Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.2, 0.09), Eigen::Vector3d(0.2, 0.2, top))})
    grasp_test::markUnknown(*vol, b);
  const GraspResult known = plan(s);
  const GraspResult blocked = planGrasps(*vol, s.params, kTarget, panda(), lut(), {});
  ASSERT_GT(known.grasps.size(), 0u);
  EXPECT_EQ(blocked.pairs, known.pairs);  // contacts and pairs are unchanged below
  EXPECT_EQ(blocked.collision_free, 0u);  // every approach needs the space above the box
  EXPECT_TRUE(blocked.grasps.empty());
}

TEST(Planner, BaselineEvaluatorsRankByTheirScores) {
  for (Evaluator e : {Evaluator::AntipodalEnergy, Evaluator::Cluster}) {
    GraspParams p;
    p.evaluator = e;
    p.max_grasps = 10;
    const GraspResult r = plan(narrowBox(), p);
    ASSERT_GE(r.grasps.size(), 3u) << evaluatorName(e);
    for (size_t i = 0; i < r.grasps.size(); ++i) {
      const Grasp& g = r.grasps[i];
      EXPECT_FALSE(g.p_fc);  // deterministic antipodal pairs have no P_fc
      EXPECT_TRUE(toJson(g).at("p_fc").is_null());
      EXPECT_TRUE(toJson(g).contains(e == Evaluator::AntipodalEnergy ? "energy" : "cluster_score"));
      // Feasible first (the wrist removes low side grasps, see NarrowBoxGetsParallelFace...),
      // each part ranked by the evaluator's score.
      if (i > 0) {
        EXPECT_GE(r.grasps[i - 1].feasible, g.feasible);
        if (r.grasps[i - 1].feasible == g.feasible) EXPECT_GE(r.grasps[i - 1].score, g.score);
      }
      if (e == Evaluator::AntipodalEnergy) {
        EXPECT_NEAR(g.score, 2.0 / (p.energy.kappa_n_per_m * g.width_m), 1e-6 * g.score);  // eq 13-14, w = 0
      } else {
        EXPECT_GT(g.score, 0.0);
        EXPECT_LE(g.score, 1.0);
      }
    }
  }
}

TEST(Planner, ReachabilityWithThePanda) {
  const GripperModel g = panda();
  const robot::RobotModel& m = grasp_test::pandaModel();
  Reachability reach = grasp_test::pandaReach(0.02);
  GraspParams p;
  p.max_grasps = 3;
  const GraspResult r = plan(narrowBox(), p, &reach);
  ASSERT_GE(r.reachable, 1u);
  for (const Grasp& gr : r.grasps) {
    if (!gr.ik_ok) continue;
    // The IK solution puts the TCP on the grasp: base * FK(q) * T_flange_tcp.
    const Eigen::Isometry3d T = reach.T_W_base * robot::framePose(m, gr.q, m.flangeId()) * g.T_flange_tcp;
    EXPECT_LT((T.translation() - gr.T_W_tcp.translation()).norm(), 1e-4);
    EXPECT_LT(rotationAngle(T, gr.T_W_tcp), 1e-3);
    EXPECT_EQ(gr.feasible, gr.configuration_valid);
  }
  EXPECT_TRUE(r.grasps[0].feasible);
  // Out of reach: collision-free grasps are listed but none is feasible.
  reach.T_W_base.translation() = Eigen::Vector3d(5, 0, 0);
  reach.ik.time_budget_s = 0.002;
  p.max_pairs_resolved = 40;
  const GraspResult far = plan(narrowBox(), p, &reach);
  EXPECT_EQ(far.reachable, 0u);
  ASSERT_GT(far.grasps.size(), 0u);
  for (const Grasp& gr : far.grasps) {
    EXPECT_TRUE(gr.collision_free);
    EXPECT_FALSE(gr.ik_ok);
    EXPECT_FALSE(gr.feasible);
  }
}

TEST(Planner, FusedNarrowBoxRanksParallelFacesFirst) {
  // After 24 noise-free views the proposed variant's gradients are still uncertain (its
  // prior tau0^2 = 0.81 dominates the few measurements per voxel), so P_fc stays below the
  // default P_thr = 0.85 (the thesis reaches it over many more frames). With every pair
  // kept, the best-ranked grasps must still be the parallel-face ones.
  GraspParams p;
  p.pairs.p_threshold = 0.0;
  p.max_grasps = 5;
  const GraspResult r = plan(fusedNarrowBox(), p);
  ASSERT_GE(r.grasps.size(), 3u) << toJson(r).at("stats").dump();
  EXPECT_GT(r.contacts.kept, 100u);
  for (const Grasp& g : r.grasps) {
    const double ax = axisAlignment(g, Eigen::Vector3d::UnitX()), ay = axisAlignment(g, Eigen::Vector3d::UnitY());
    EXPECT_GT(std::max(ax, ay), std::cos(15 * M_PI / 180)) << toJson(g).dump();
    EXPECT_GT(g.p_fc.value(), 0.0);
  }
  std::printf("fused narrow box: %s, top P_fc %.3f\n", toJson(r).at("stats").dump().c_str(), r.grasps[0].p_fc.value());
}

TEST(Planner, JsonAndDeterminism) {
  GraspParams p;
  const GraspResult a = plan(narrowBox(), p), b = plan(narrowBox(), p);
  const nlohmann::json ja = toJson(a);
  EXPECT_EQ(ja.dump(), toJson(b).dump());
  ASSERT_FALSE(ja.at("grasps").empty());
  const nlohmann::json& g = ja.at("grasps")[0];
  for (const char* key : {"pose", "width_m", "contacts", "p_fc", "score", "clearance_m", "collision_free", "ik_ok",
                          "configuration_valid", "feasible", "q_rad"})
    EXPECT_TRUE(g.contains(key)) << key;
  EXPECT_TRUE(g.at("q_rad").is_null());
  // Without a robot the reachability fields are null, not false / 0.
  EXPECT_TRUE(g.at("ik_ok").is_null());
  EXPECT_TRUE(ja.at("stats").at("reachable").is_null());
  for (const char* key :
       {"tcp_pose", "flange_pose", "pregrasp_pose", "approach_distance_m", "opening_m", "expected_width_m", "checks"})
    EXPECT_TRUE(g.contains(key)) << key;
  EXPECT_TRUE(g.at("checks").at("hand_free").get<bool>());
  EXPECT_TRUE(g.at("checks").at("approach").get<bool>());
  EXPECT_TRUE(g.at("checks").at("support_plane").is_null());  // no plane given
  EXPECT_TRUE(g.at("checks").at("ik").is_null());
  const auto& R = g.at("pose").at("rotation");
  const auto& q = g.at("pose").at("quaternion_xyzw");
  ASSERT_EQ(R.size(), 9u);
  ASSERT_EQ(q.size(), 4u);
  const Eigen::Matrix3d Rq =
      Eigen::Quaterniond(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>())
          .toRotationMatrix();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(Rq(i / 3, i % 3), R[i].get<double>(), 1e-9);
  EXPECT_EQ(g.at("contacts").size(), 2u);
  EXPECT_NEAR(g.at("width_m").get<double>(), a.grasps[0].width_m, 1e-15);
  const auto& st = ja.at("stats");
  for (const char* key :
       {"contacts", "pairs", "pairs_resolved", "collision_free", "reachable", "best_p_fc", "pose_min_weight"})
    EXPECT_TRUE(st.contains(key)) << key;
  // The eq 108 gate as applied: the default -1 resolves to the extraction's weight threshold.
  const fusion::FusionParams& fp = narrowBox().params;
  const double gate =
      fusion::usesSigmaThreshold(fp.variant) ? 1.0 / (fp.sigma_threshold * fp.sigma_threshold) : fp.weight_threshold;
  EXPECT_DOUBLE_EQ(st.at("pose_min_weight").get<double>(), gate);
  GraspParams literal = p;
  literal.poses.min_weight = 0;
  EXPECT_EQ(plan(narrowBox(), literal).pose_min_weight, 0.0);
  EXPECT_EQ(p.toJson().at("evaluator"), "probabilistic");
  EXPECT_THROW(planGrasps(narrowBox().volume(), narrowBox().params, Eigen::AlignedBox3d(), panda(), lut(), p),
               UsageError);
}

TEST(Planner, FcLutCacheBuildsOnceAndReloads) {
  const std::filesystem::path dir = std::filesystem::path(PROBGRASP_TEST_TMP) / "grasp_fc_cache";
  std::filesystem::remove_all(dir);
  const char* old = std::getenv("PROBGRASP_CACHE_DIR");
  const std::string saved = old ? old : "";
  setenv("PROBGRASP_CACHE_DIR", dir.c_str(), 1);
  stats::FcLutParams p;
  p.n_angle = 10;
  p.n_ratio = 12;
  p.trials = 500;
  const stats::FcLut a = loadOrBuildFcLut("", p);
  ASSERT_TRUE(std::filesystem::exists(dir / "fc_lut"));
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "fc_lut")) files += e.path().extension() == ".bin";
  EXPECT_EQ(files, 1u);
  const stats::FcLut b = loadOrBuildFcLut("", p);
  EXPECT_EQ(a.values(), b.values());
  p.trials = 600;  // other parameters: another file
  loadOrBuildFcLut("", p);
  files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "fc_lut")) files += e.path().extension() == ".bin";
  EXPECT_EQ(files, 2u);
  EXPECT_THROW(loadOrBuildFcLut((dir / "missing.bin").string()), DataError);
  if (old) {
    setenv("PROBGRASP_CACHE_DIR", saved.c_str(), 1);
  } else {
    unsetenv("PROBGRASP_CACHE_DIR");
  }
}

TEST(Planner, ShortcutsGiveTheExhaustiveGraspsBitForBit) {
  // The pose resolution's bounded search with its shortcuts (axis rejection, probe order,
  // hints) against every pose evaluated in full: same grasps, same order, same numbers.
  for (const FusedScene* s : {&narrowBox(), &cylinder(), &flatBox(), &fusedNarrowBox()}) {
    GraspParams fast, full;
    fast.pairs.p_threshold = full.pairs.p_threshold = s == &fusedNarrowBox() ? 0.0 : 0.85;
    fast.max_grasps = full.max_grasps = 8;
    fast.max_pairs_resolved = full.max_pairs_resolved = 300;
    const GraspResult a = plan(*s, fast);
    const GraspResult b = [&] {
      const tuning::ScopedPoseTuning all(pose_test::exhaustive());
      return plan(*s, full);
    }();
    ASSERT_EQ(a.grasps.size(), b.grasps.size());
    EXPECT_EQ(a.pairs_resolved, b.pairs_resolved);
    EXPECT_EQ(a.collision_free, b.collision_free);
    EXPECT_EQ(toJson(a).dump(), toJson(b).dump());
    for (size_t i = 0; i < a.grasps.size(); ++i) {
      EXPECT_EQ(a.grasps[i].tsdf_sum, b.grasps[i].tsdf_sum);
      EXPECT_EQ(a.grasps[i].clearance_m, b.grasps[i].clearance_m);
      EXPECT_TRUE(a.grasps[i].T_W_tcp.matrix() == b.grasps[i].T_W_tcp.matrix());
    }
  }
}

TEST(Planner, BestPfcIsTheMaximumOverAllPairsEvenBelowTheThreshold) {
  // The fused box (24 views) has no pair above 0.85: best_p_fc is still the largest P_fc
  // of any pair within the opening (brute force over the same contacts), below P_thr.
  const FusedScene& s = fusedNarrowBox();
  GraspParams p;
  const GraspResult r = plan(s, p);
  EXPECT_EQ(r.pairs, 0u);
  const ContactSet cs = extractContacts(s.volume(), s.params, kTarget, p.contacts);
  PairParams pp = p.pairs;
  pp.max_width_m = std::min(pp.max_width_m, panda().max_opening_m);
  const float want = bestPairProbabilityBruteForce(cs.contacts, lut(), pp);
  EXPECT_GT(want, 0.f);
  EXPECT_EQ(r.best_p_fc, double(want));
  EXPECT_LE(r.best_p_fc, 0.85);
  EXPECT_EQ(toJson(r).at("stats").at("best_p_fc").get<double>(), double(want));
  // With a threshold below that maximum the same pair passes and is the best one.
  p.pairs.p_threshold = 0.5 * want;
  const GraspResult low = plan(s, p);
  EXPECT_GT(low.pairs, 0u);
  EXPECT_EQ(low.best_p_fc, double(want));
}
