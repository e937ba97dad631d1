// The integrators through the volume: Alg 2 / eq 33-34 / eq 27-28 against direct batch
// computations on the same measurement list, eq 55 values, free-space marking vs carving
// (notes 1 and 6), the 85 deg rejection, plane and sphere convergence, memory refusal.
#include <cmath>

#include <gtest/gtest.h>

#include "analytic_scenes.hpp"
#include "probgrasp/core/camera_model.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/fusion/weights.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;
using probgrasp::scenes::makeFrame;
using probgrasp::scenes::planeHit;
using probgrasp::scenes::smallIntrinsics;
using probgrasp::scenes::sphereHit;

namespace {

FusionParams columnParams(Variant v) {
  FusionParams p;
  p.variant = v;
  p.voxel_size_m = 0.001;
  p.truncation_m = 0.004;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.008, -0.008, 0.288), Eigen::Vector3d(0.008, 0.008, 0.312));
  p.allocation = "dense";
  p.tau0_sq = 0.8;
  p.v0 = 0.8;
  return p;
}

DepthFrame frontoPlane(const Intrinsics& k, double z, int index = 0) {
  return makeFrame(k, Transform::Identity(), planeHit(Eigen::Vector3d::UnitZ(), z), index);
}

}  // namespace

TEST(BylowWeights, Eq55ValuesPerNote6) {
  // Hand values: w_lin(0.5) = 0.5 / (2/3) = 0.75; w_exp(0.5) = exp(-12/36) = exp(-1/3).
  EXPECT_DOUBLE_EQ(bylowLinWeight(0.2), 1.0);
  EXPECT_DOUBLE_EQ(bylowExpWeight(-0.2), 1.0);
  EXPECT_NEAR(bylowLinWeight(0.5), 0.75, 1e-15);
  EXPECT_NEAR(bylowLinWeight(-0.5), 0.75, 1e-15);
  EXPECT_NEAR(bylowExpWeight(0.5), 0.7165313105737893, 1e-15);
  EXPECT_NEAR(bylowExpWeight(-1.0), 0.004827949993831441, 1e-15);  // exp(-16/3)
  EXPECT_NEAR(bylowLinWeight(0.9), 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(bylowLinWeight(1.0), 0.0);
  EXPECT_DOUBLE_EQ(bylowLinWeight(1.01), 0.0);
  EXPECT_DOUBLE_EQ(bylowExpWeight(1.01), 0.0);
  EXPECT_DOUBLE_EQ(bylowConstWeight(1.0), 1.0);
  EXPECT_DOUBLE_EQ(bylowConstWeight(-1.01), 0.0);
  // continuity at 1/3
  EXPECT_NEAR(bylowLinWeight(1.0 / 3 + 1e-12), 1.0, 1e-9);
  EXPECT_NEAR(bylowExpWeight(1.0 / 3 + 1e-12), 1.0, 1e-9);
}

// One voxel, a sequence of fronto-parallel planes: the measurement list (t_i, sigma_i^2) is
// computed here from geometry and the noise model, then compared with the voxel state.
TEST(Integrators, VoxelStateEqualsBatchComputationOnTheSameMeasurements) {
  const Intrinsics k = smallIntrinsics(32, 24, 60);
  const sensor::AhnD435Model noise;
  const Eigen::Vector3i ijk(10, 5, 12);
  const double offsets_mm[] = {-1.5, 0.8, 2.5, -0.4, 6.0, 1.1, -5.0, 0.3, -2.9, 1.9};
  for (Variant var : {Variant::Proposed, Variant::SensorModel, Variant::Traditional, Variant::BylowExp,
                      Variant::BylowLin, Variant::BylowConst}) {
    const FusionParams p = columnParams(var);
    auto integ = makeIntegrator(p, noise);
    const Eigen::Vector3d c = integ->volume().voxelCenter(ijk);
    const PixelProjection px = projectToPixel(c, k);
    ASSERT_TRUE(px.valid);
    const double xi = p.truncation_m;
    auto ref = ProbabilisticState<double>::prior(p.tau0_sq, p.v0);
    double num = 0, den = 0;  // weighted sums for the batch estimators
    int i = 0;
    for (double off : offsets_mm) {
      const double z = c.z() + off * 1e-3;
      const DepthFrame f = frontoPlane(k, z, i++);
      integ->integrate(f, k);
      const double zm = f.depth(px.u, px.v);
      const double psi = zm - c.z();
      if (psi < -xi) continue;
      const double t = std::min(psi / xi, 1.0);
      if (var == Variant::Traditional) {
        num += t, den += 1;  // eq 26: plain mean
        continue;
      }
      if (psi > xi) continue;
      // fronto-parallel plane: normal = optical axis, theta = angle of the pixel ray
      const Eigen::Vector3d P = backproject(px.u, px.v, zm, k);
      const double theta = std::acos(P.z() / P.norm());
      const double s = noise.sigma(zm, theta) / xi, s2 = s * s;
      double w = 1;
      if (var == Variant::Proposed) probabilisticUpdate(ref, t, s2);
      if (var == Variant::SensorModel) w = 1 / s2;  // eq 33-34 closed form: mu = sum(t/s2)/sum(1/s2)
      if (var == Variant::BylowExp) w = bylowExpWeight(t);
      if (var == Variant::BylowLin) w = bylowLinWeight(t);
      if (var == Variant::BylowConst) w = bylowConstWeight(t);
      num += w * t, den += w;
    }
    const auto got = integ->volume().voxel(ijk);
    ASSERT_TRUE(got) << variantName(var);
    ASSERT_EQ(got->state(), VoxelState::Measured) << variantName(var);
    if (var == Variant::Proposed) {
      EXPECT_NEAR(got->mu, ref.mu, 2e-4);
      EXPECT_NEAR(got->tau_sq, ref.tau_sq, 2e-4 * std::max(1.0, std::abs(ref.tau_sq)));
      EXPECT_NEAR(got->v, ref.v, 2e-4 * std::max(1.0, ref.v));
      EXPECT_NEAR(got->W, ref.W, 2e-4 * ref.W);
    } else {
      EXPECT_NEAR(got->mu, num / den, 2e-4) << variantName(var);
      EXPECT_NEAR(got->W, den, 2e-4 * den) << variantName(var);
    }
  }
}

// Notes 1 and 6: band variants never fuse |psi| > xi, mark never-measured voxels in front
// as known-free (until a valid measurement), leave measured ones alone; traditional fuses
// every psi >= -xi with t clamped to 1 ("carving").
TEST(Integrators, FreeSpaceMarkingVersusTraditionalCarving) {
  const Intrinsics k = smallIntrinsics(32, 24, 60);
  const sensor::ConstantModel noise(0.0005);
  const Eigen::Vector3i iA(8, 8, 12);
  for (Variant var : {Variant::Proposed, Variant::Traditional}) {
    auto integ = makeIntegrator(columnParams(var), noise);
    const TsdfVolume& vol = integ->volume();
    const double xi = 0.004;
    const double zA = vol.voxelCenter(iA).z();
    const Eigen::Vector3i iB = iA - Eigen::Vector3i(0, 0, 8);  // 2 xi in front
    const Eigen::Vector3i iC = iA + Eigen::Vector3i(0, 0, 8);  // 2 xi behind
    integ->integrate(frontoPlane(k, zA, 0), k);
    const VoxelValue a1 = *vol.voxel(iA);
    EXPECT_EQ(a1.state(), VoxelState::Measured);
    EXPECT_EQ(vol.voxel(iC)->state(), VoxelState::Unknown) << "psi < -xi must stay untouched";
    if (var == Variant::Proposed) {
      EXPECT_EQ(vol.voxel(iB)->state(), VoxelState::Free);
    } else {
      EXPECT_EQ(vol.voxel(iB)->state(), VoxelState::Measured);
      EXPECT_FLOAT_EQ(vol.voxel(iB)->mu, 1.f);
    }
    // second surface 2.5 xi behind A
    integ->integrate(frontoPlane(k, zA + 2.5 * xi, 1), k);
    const VoxelValue a2 = *vol.voxel(iA);
    const VoxelValue c2 = *vol.voxel(iC);
    EXPECT_EQ(c2.state(), VoxelState::Measured);
    EXPECT_NEAR(c2.mu, 0.5, 1e-3);
    if (var == Variant::Proposed) {
      EXPECT_EQ(a2.mu, a1.mu) << "a measured voxel seen with psi > xi is not fused";
      EXPECT_EQ(a2.W, a1.W);
      EXPECT_EQ(vol.voxel(iB)->state(), VoxelState::Free);
    } else {
      EXPECT_NEAR(a2.mu, (a1.mu + 1.f) / 2.f, 1e-6) << "traditional fuses t = 1";
      EXPECT_EQ(a2.W, 2.f);
      EXPECT_FLOAT_EQ(vol.voxel(iB)->mu, 1.f);
      EXPECT_EQ(vol.voxel(iB)->W, 2.f);
    }
    // a surface at B: the free mark ends with the first valid measurement
    const double zB = vol.voxelCenter(iB).z();
    integ->integrate(frontoPlane(k, zB, 2), k);
    const VoxelValue b3 = *vol.voxel(iB);
    EXPECT_EQ(b3.state(), VoxelState::Measured);
    if (var == Variant::Proposed) {
      const double s2 = std::pow(0.0005 / xi, 2);
      EXPECT_NEAR(b3.W, 1.0 / (s2 + 0.8), 1e-4) << "restarted from the prior";
      EXPECT_NEAR(b3.mu, 0.0, 1e-4);
    } else {
      EXPECT_NEAR(b3.mu, 2.0 / 3.0, 1e-4);  // (1 + 1 + 0) / 3
    }
  }
}

TEST(Integrators, RejectsGrazingIncidenceBeyond85Degrees) {
  // narrow field of view so that neighbouring pixels stay within the depth-jump limit
  const Intrinsics k = smallIntrinsics(32, 24, 600);
  const sensor::ConstantModel noise(0.0005);
  // plane through (0, 0, 0.3) whose normal is 87 deg from the optical axis
  const double a = 87.0 * M_PI / 180.0;
  const Eigen::Vector3d n(std::sin(a), 0, -std::cos(a));
  const DepthFrame f = makeFrame(k, Transform::Identity(), planeHit(n, n.dot(Eigen::Vector3d(0, 0, 0.3))));
  FusionParams p = columnParams(Variant::Proposed);
  p.allocation = "sparse";
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.05, -0.05, 0.2), Eigen::Vector3d(0.05, 0.05, 0.4));
  auto prop = makeIntegrator(p, noise);
  prop->integrate(f, k);
  EXPECT_EQ(prop->allocatedVoxels(), 0u) << "every pixel is beyond 85 deg";
  p.variant = Variant::Traditional;
  auto trad = makeIntegrator(p, noise);
  trad->integrate(f, k);
  EXPECT_GT(trad->allocatedVoxels(), 0u);
  // the same plane at 60 deg is fused by proposed
  const double b = 60.0 * M_PI / 180.0;
  const Eigen::Vector3d n2(std::sin(b), 0, -std::cos(b));
  p.variant = Variant::Proposed;
  auto prop2 = makeIntegrator(p, noise);
  prop2->integrate(makeFrame(k, Transform::Identity(), planeHit(n2, n2.dot(Eigen::Vector3d(0, 0, 0.3)))), k);
  EXPECT_GT(prop2->allocatedVoxels(), 0u);
}

namespace {
std::vector<DepthFrame> sphereFrames(const Intrinsics& k, const Eigen::Vector3d& c, double r, int n) {
  std::vector<DepthFrame> frames;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * M_PI * i / n;
    const Eigen::Vector3d eye = c + 0.2 * Eigen::Vector3d(std::cos(phi) * 0.8, 0.45, std::sin(phi) * 0.8).normalized();
    frames.push_back(makeFrame(k, scenes::lookAt(eye, c), sphereHit(c, r), i));
  }
  return frames;
}
}  // namespace

TEST(Integrators, SphereConvergesToTheAnalyticSignedDistance) {
  const Intrinsics k = smallIntrinsics(160, 120, 280);
  const Eigen::Vector3d c(0.01, -0.02, 0.3);
  const double r = 0.02;
  const sensor::ConstantModel noise(0.0003);
  const auto frames = sphereFrames(k, c, r, 8);
  for (Variant var : {Variant::Proposed, Variant::Traditional, Variant::SensorModel, Variant::BylowLin}) {
    FusionParams p;
    p.variant = var;
    p.voxel_size_m = 0.0015;
    p.truncation_m = 0.0045;
    p.bounds = Eigen::AlignedBox3d(c - Eigen::Vector3d::Constant(0.03), c + Eigen::Vector3d::Constant(0.03));
    p.allocation = "sparse";
    auto integ = makeIntegrator(p, noise);
    for (const auto& f : frames) integ->integrate(f, k);
    const auto pts = integ->extractSurface({});
    ASSERT_GT(pts.size(), 500u) << variantName(var);
    double sum = 0, worst = 0, ndot = 0;
    for (const auto& sp : pts) {
      const Eigen::Vector3d q = sp.position.cast<double>();
      const double e = std::abs((q - c).norm() - r);
      sum += e;
      worst = std::max(worst, e);
      ndot += sp.normal.cast<double>().dot((q - c).normalized());
    }
    EXPECT_LT(sum / pts.size(), 0.1 * p.voxel_size_m) << variantName(var);
    EXPECT_GT(sum, 0.0);
    EXPECT_LT(worst, 0.6 * p.voxel_size_m) << variantName(var);
    EXPECT_GT(ndot / pts.size(), 0.97) << variantName(var) << ": normals point out of the surface";
    // voxels next to the surface hold the (projective ~ Euclidean near the zero crossing) distance
    const TsdfVolume& vol = integ->volume();
    const Eigen::Vector3d towards_cam0 = (frames[0].T_W_C.translation() - c).normalized();
    const Eigen::Vector3d probe = c + towards_cam0 * (r + 0.0005);
    const auto d = vol.distance(probe);
    ASSERT_TRUE(d) << variantName(var);
    EXPECT_NEAR(*d, 0.0005, 0.4 * p.voxel_size_m) << variantName(var);
  }
}

TEST(Integrators, TiltedPlaneConverges) {
  const Intrinsics k = smallIntrinsics(96, 72, 300);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, 0.3, -1).normalized();
  const double cpl = n.dot(Eigen::Vector3d(0, 0, 0.3));
  const sensor::AhnD435Model noise;
  FusionParams p;
  p.variant = Variant::Proposed;
  p.voxel_size_m = 0.002;
  p.truncation_m = 0.006;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.05, -0.05, 0.25), Eigen::Vector3d(0.05, 0.05, 0.35));
  auto integ = makeIntegrator(p, noise);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d eye(0.02 * std::cos(i), 0.02 * std::sin(i), 0);
    integ->integrate(makeFrame(k, scenes::lookAt(eye, Eigen::Vector3d(0, 0, 0.3)), planeHit(n, cpl), i), k);
  }
  ExtractionParams ep;
  ep.apply_threshold = false;
  ep.crop = Eigen::AlignedBox3d(Eigen::Vector3d(-0.03, -0.03, 0.25), Eigen::Vector3d(0.03, 0.03, 0.35));
  const auto pts = integ->extractSurface(ep);
  ASSERT_GT(pts.size(), 300u);
  double sum = 0;
  for (const auto& sp : pts) sum += std::abs(n.dot(sp.position.cast<double>()) - cpl);
  EXPECT_LT(sum / pts.size(), 0.05 * p.voxel_size_m);
}

TEST(Volume, RefusesAVolumeAboveTheMemoryLimit) {
  const sensor::ConstantModel noise;
  FusionParams p;
  p.variant = Variant::Proposed;
  p.voxel_size_m = 0.001;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.5));
  p.allocation = "dense";
  p.memory_limit_bytes = 64e6;  // dense 500^3 x 16 B = 2 GB
  EXPECT_THROW(makeIntegrator(p, noise), DataError);
  try {
    makeIntegrator(p, noise);
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("memory_limit_gb"), std::string::npos) << e.what();
  }
  // sparse: the table fits, the allocation during integration does not
  p.allocation = "sparse";
  p.memory_limit_bytes = 1.5e6;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, -0.1, 0.2), Eigen::Vector3d(0.1, 0.1, 0.4));
  auto integ = makeIntegrator(p, noise);
  const Intrinsics k = smallIntrinsics(64, 48, 60);
  EXPECT_THROW(integ->integrate(frontoPlane(k, 0.3), k), DataError);
}

TEST(Integrators, DepthSizeMismatchIsADataError) {
  const sensor::ConstantModel noise;
  auto integ = makeIntegrator(columnParams(Variant::Traditional), noise);
  DepthFrame f = frontoPlane(smallIntrinsics(16, 12), 0.3);
  f.source = "frame_7.png";
  EXPECT_THROW(integ->integrate(f, smallIntrinsics(32, 24)), DataError);
}

TEST(Variants, NamesRoundTripAndUnknownIsAUsageError) {
  for (Variant v : {Variant::Proposed, Variant::SensorModel, Variant::BylowExp, Variant::BylowLin, Variant::BylowConst,
                    Variant::Traditional, Variant::Open3D, Variant::Open3DScalable})
    EXPECT_EQ(parseVariant(variantName(v)), v);
  EXPECT_THROW(parseVariant("kinfu"), UsageError);
  EXPECT_TRUE(usesSigmaThreshold(Variant::Proposed));
  EXPECT_FALSE(usesSigmaThreshold(Variant::BylowExp));
}
