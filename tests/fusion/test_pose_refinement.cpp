// ICP pose refinement (thesis 2.2.4, eq 16-17): the linearised step against an independent
// least-squares solve of eq 17, recovery of a known 4 mm / 1 deg perturbation of a view
// against a volume fused from the true poses, and degenerate inputs that must leave the pose
// unchanged and say why.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/QR>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/pose_refinement.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "test_pose_refinement_scene.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;
using probgrasp::scenes::Tabletop;

namespace {

constexpr double kDeg = M_PI / 180.0;

FusionParams tabletopParams() {
  FusionParams p;
  p.variant = Variant::Traditional;
  p.voxel_size_m = 0.001;
  p.truncation_m = 0.004;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.14, -0.14, -0.01), Eigen::Vector3d(0.14, 0.14, 0.05));
  p.allocation = "sparse";
  return p;
}

std::unique_ptr<Integrator> fuseTrueViews(const Tabletop& scene, int n) {
  static const sensor::ConstantModel noise(0.0005);
  auto integ = makeIntegrator(tabletopParams(), noise);
  const Intrinsics k = scenes::tabletopIntrinsics();
  for (int i = 0; i < n; ++i) integ->integrate(scenes::makeFrame(k, scenes::tabletopView(i), scene, i), k);
  return integ;
}

double rotationError(const Transform& a, const Transform& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
}

}  // namespace

TEST(PointToPlaneStep, MatchesAnIndependentSolveOfEq17) {
  // Random pairs; the step must equal the least-squares solution of the eq 17 system
  // A x = b (rows [p x n, n], b = (q - p) . n) solved by QR, composed as PCL documents
  // (R = Rz(gamma) Ry(beta) Rx(alpha)).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3f> src, dst, nrm;
  const Transform truth = Transform(Eigen::Translation3d(0.002, -0.001, 0.003) *
                                    Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::MatrixXd A(200, 6);
  Eigen::VectorXd b(200);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(0.1 * g(rng), 0.1 * g(rng), 0.5 + 0.05 * g(rng));
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d q = truth * p + 1e-4 * g(rng) * n;  // off the plane a little
    src.push_back(p.cast<float>());
    dst.push_back(q.cast<float>());
    nrm.push_back(n.cast<float>());
    const Eigen::Vector3d ps = src.back().cast<double>(), qs = dst.back().cast<double>(),
                          ns = nrm.back().cast<double>();
    A.row(i).head<3>() = ps.cross(ns).transpose();
    A.row(i).tail<3>() = ns.transpose();
    b(i) = (qs - ps).dot(ns);
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(x(2), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(x(1), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(x(0), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Transform step = pointToPlaneStep(src, dst, nrm);
  // PCL accumulates A^T A in double but forms each row's products in float: 1e-7 relative.
  EXPECT_LT((step.linear() - R).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((step.translation() - x.tail<3>()).cwiseAbs().maxCoeff(), 1e-6);
  // ... and, the angles being small, close to the true motion (second-order error).
  EXPECT_LT((step.translation() - truth.translation()).norm(), 1e-4);
  EXPECT_LT(rotationError(step, truth), 1e-3);
}

TEST(IcpRefinement, RecoversA4mm1degPerturbation) {
  const Tabletop scene;
  const auto integ = fuseTrueViews(scene, 5);
  const Intrinsics k = scenes::tabletopIntrinsics();
  IcpParams p;
  p.iterations = 3;
  p.max_distance_m = 0.02;  // the 1 deg tilt alone moves points at 0.3 m by 5 mm
  for (int view : {5, 7}) {
    const Transform truth = scenes::tabletopView(view);
    const DepthFrame f = scenes::makeFrame(k, truth, scene, view);
    const Transform reported =
        scenes::perturb(truth, 0.004 * Eigen::Vector3d(1, -2, 1).normalized(), Eigen::Vector3d(-1, 1, 2), 1.0 * kDeg);
    ASSERT_NEAR((reported.translation() - truth.translation()).norm(), 0.004, 1e-12);
    ASSERT_NEAR(rotationError(reported, truth), 1.0 * kDeg, 1e-12);
    const IcpResult r = alignToModel(integ->volume(), f.depth, k, reported, p, 0.05, 3.0);
    ASSERT_TRUE(r.applied) << r.status;
    EXPECT_EQ(r.status, "ok");
    EXPECT_EQ(r.iterations, 3);
    EXPECT_GT(r.inliers, 1000u);
    const double dt = (r.T_W_C.translation() - truth.translation()).norm();
    const double dr = rotationError(r.T_W_C, truth);
    EXPECT_LT(dt, 0.0005) << "view " << view;
    EXPECT_LT(dr, 0.1 * kDeg) << "view " << view;
    EXPECT_LT(r.rms_m, 0.25 * r.rms_initial_m) << "view " << view;
  }
}

TEST(IcpRefinement, TooFewInliersLeavesThePoseUnchanged) {
  const Tabletop scene;
  const auto integ = fuseTrueViews(scene, 3);
  const Intrinsics k = scenes::tabletopIntrinsics();
  const Transform reported = scenes::tabletopView(4);
  IcpParams p;
  // An almost empty incoming frame: a handful of valid pixels.
  DepthFrame f = scenes::makeFrame(k, reported, scene);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (u > 20 || v > 20) f.depth(u, v) = 0;
  const IcpResult r = alignToModel(integ->volume(), f.depth, k, reported, p, 0.05, 3.0);
  EXPECT_FALSE(r.applied);
  EXPECT_TRUE(r.T_W_C.isApprox(reported, 0.0));
  EXPECT_NE(r.status.find("too few inliers"), std::string::npos) << r.status;

  // An empty model (nothing fused yet): no ray-cast surface at all.
  static const sensor::ConstantModel noise(0.0005);
  const auto empty = makeIntegrator(tabletopParams(), noise);
  const IcpResult e =
      alignToModel(empty->volume(), scenes::makeFrame(k, reported, scene).depth, k, reported, p, 0.05, 3.0);
  EXPECT_FALSE(e.applied);
  EXPECT_EQ(e.model_pixels, 0u);
  EXPECT_TRUE(e.T_W_C.isApprox(reported, 0.0));
  EXPECT_NE(e.status.find("too few inliers"), std::string::npos) << e.status;
}

TEST(IcpRefinement, APlaneAloneIsDegenerateAndLeavesThePoseUnchanged) {
  Tabletop floor;
  floor.floor_only = true;
  const auto integ = fuseTrueViews(floor, 3);
  const Intrinsics k = scenes::tabletopIntrinsics();
  const Transform truth = scenes::tabletopView(4);
  const Transform reported =
      scenes::perturb(truth, Eigen::Vector3d(0.002, 0.001, 0), Eigen::Vector3d::UnitZ(), 0.5 * kDeg);
  const IcpResult r =
      alignToModel(integ->volume(), scenes::makeFrame(k, truth, floor).depth, k, reported, IcpParams{}, 0.05, 3.0);
  EXPECT_FALSE(r.applied);
  EXPECT_TRUE(r.T_W_C.isApprox(reported, 0.0));
  EXPECT_NE(r.status.find("degenerate"), std::string::npos) << r.status;
}

TEST(PoseRefiner, FirstFrameDefinesTheModelAndTheCorrectionRuns) {
  // Reported poses = truth displaced by a drift that grows 1 mm per frame along x (plus
  // 0.2 deg per frame about z): the refiner must keep every used pose near the truth and
  // report the accumulated correction (about the drift) per frame.
  const Tabletop scene;
  FusionParams fp = tabletopParams();
  static const sensor::ConstantModel noise(0.0005);
  auto integ = makeIntegrator(fp, noise);
  const Intrinsics k = scenes::tabletopIntrinsics();
  IcpParams ip;
  ip.iterations = 3;
  PoseRefiner refiner(ip, fp.min_depth_m, fp.max_depth_m);
  for (int i = 0; i < 6; ++i) {
    const Transform truth = scenes::tabletopView(i);
    DepthFrame f = scenes::makeFrame(k, truth, scene, i);
    f.T_W_C = scenes::perturb(truth, Eigen::Vector3d(0.001 * i, 0, 0), Eigen::Vector3d::UnitZ(), 0.2 * i * kDeg);
    const Transform used = refiner.refine(integ->volume(), f, k);
    EXPECT_LT((used.translation() - truth.translation()).norm(), 0.0005) << "frame " << i;
    EXPECT_LT(rotationError(used, truth), 0.1 * kDeg) << "frame " << i;
    f.T_W_C = used;
    integ->integrate(f, k);
  }
  const auto& c = refiner.corrections();
  ASSERT_EQ(c.size(), 6u);
  EXPECT_FALSE(c[0].refined);
  EXPECT_DOUBLE_EQ(c[0].translation_m, 0.0);
  for (int i = 1; i < 6; ++i) {
    EXPECT_TRUE(c[i].refined) << c[i].status;
    EXPECT_NEAR(c[i].translation_m, 0.001 * i, 0.0005) << "frame " << i;
    EXPECT_NEAR(c[i].rotation_rad, 0.2 * i * kDeg, 0.1 * kDeg) << "frame " << i;
  }
  const nlohmann::json j = c[3].toJson();
  EXPECT_EQ(j.at("frame"), 3);
  EXPECT_TRUE(j.at("refined").get<bool>());
  EXPECT_GT(j.at("inliers").get<int>(), 0);
}

TEST(PoseRefinementParams, ConfigKeysAndValidation) {
  FusionParams p;
  applyFusionConfig(p,
                    {{"refine_poses", "icp"},
                     {"icp_iterations", 3},
                     {"icp_max_distance_m", 0.005},
                     {"icp_max_normal_angle_deg", 20},
                     {"icp_min_inliers", 100},
                     {"icp_pixel_stride", 1}},
                    "test");
  EXPECT_EQ(p.refine_poses, PoseRefinement::Icp);
  EXPECT_EQ(p.icp.iterations, 3);
  EXPECT_DOUBLE_EQ(p.icp.max_distance_m, 0.005);
  EXPECT_NEAR(p.icp.max_normal_angle_rad, 20 * kDeg, 1e-15);
  EXPECT_EQ(p.icp.min_inliers, 100);
  EXPECT_EQ(p.icp.pixel_stride, 1);
  const nlohmann::json j = p.toJson();
  EXPECT_EQ(j.at("refine_poses"), "icp");
  EXPECT_NEAR(j.at("icp_max_normal_angle_deg").get<double>(), 20.0, 1e-12);
  FusionParams q;
  EXPECT_THROW(applyFusionConfig(q, {{"refine_poses", "gicp"}}, "test"), DataError);
  EXPECT_THROW(applyFusionConfig(q, {{"icp_iterations", 4}}, "test"), DataError);
  EXPECT_THROW(applyFusionConfig(q, {{"icp_iterations", 1.5}}, "test"), DataError);
  EXPECT_THROW(applyFusionConfig(q, {{"icp_max_distance", 0.01}}, "test"), DataError);
  EXPECT_EQ(parsePoseRefinement("none"), PoseRefinement::None);
  EXPECT_THROW(parsePoseRefinement("ICP"), UsageError);
}
