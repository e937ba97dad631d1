// Ray casting a volume fused from noisy views (issue 3): is the traditional variant's
// cast on noisy data limited by the cast or by the estimator? Scene: the analytic plane
// z = 0.3 m seen by six cameras from above (all tilted by the same 22 deg), per-pixel
// Gaussian depth noise (seeded), 0.5 mm voxels, xi = 3 voxels. Yardsticks: the exact plane
// depth of each pixel (closed form, scenes::planeHit); the closed-form zero crossing of
// the traditional estimator (t = min(psi/xi, 1) averaged over every psi >= -xi, note 1):
// the clamp in front and the cut behind make it sit behind the surface once the noise
// nears xi; and the extracted cloud's distance to the plane. A cast bug (wrong crossing,
// skipped blocks, weight test) would break the agreement.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_scenes.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

constexpr double kVoxel = 0.0005;
constexpr double kPlaneZ = 0.3;

Transform view(int i) {
  const double phi = 1.1 * i;
  const Eigen::Vector3d target(0, 0, kPlaneZ);
  const Eigen::Vector3d eye =
      target + 0.25 * Eigen::Vector3d(0.4 * std::cos(phi), 0.4 * std::sin(phi), 1.0).normalized();
  return scenes::lookAt(eye, target, Eigen::Vector3d::UnitX());
}

double median(std::vector<double> e) {
  if (e.empty()) return std::nan("");
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

struct NoisyResult {
  size_t eligible = 0, hit = 0;
  double cast_median_abs = 0, cast_median_signed = 0;    // [voxels] vs the exact depth
  double cloud_median_abs = 0, cloud_median_signed = 0;  // [voxels] along the plane normal, away from the cameras
};

NoisyResult castNoisy(Variant variant, double noise_voxels) {
  static const sensor::EnsensoModel noise_model;
  const Intrinsics k = scenes::smallIntrinsics(96, 72, 300);
  const auto plane = scenes::planeHit(Eigen::Vector3d::UnitZ(), kPlaneZ);
  FusionParams p;
  p.variant = variant;
  p.voxel_size_m = kVoxel;
  p.truncation_m = 3 * kVoxel;
  p.bounds =
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.04, -0.04, kPlaneZ - 0.01), Eigen::Vector3d(0.04, 0.04, kPlaneZ + 0.01));
  p.allocation = "sparse";
  auto integ = makeIntegrator(p, noise_model);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> gauss(0.0, noise_voxels * kVoxel);
  for (int i = 0; i < 6; ++i) {
    DepthFrame f = scenes::makeFrame(k, view(i), plane, i);
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u)
        if (f.depth(u, v) > 0) f.depth(u, v) = static_cast<float>(f.depth(u, v) + gauss(rng));
    integ->integrate(f, k);
  }
  const Transform T = view(1);
  const DepthFrame truth = scenes::makeFrame(k, T, plane);
  const RaycastResult r = raycast(integ->volume(), k, T);
  NoisyResult out;
  std::vector<double> abs_e, signed_e;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double z = truth.depth(u, v);
      if (!(z > 0)) continue;
      const Eigen::Vector3d P = T * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      if (!integ->volume().distance(P)) continue;
      ++out.eligible;
      if (!(r.depth(u, v) > 0)) continue;
      ++out.hit;
      abs_e.push_back(std::abs(r.depth(u, v) - z) / kVoxel);
      // Depth error along the ray -> along the plane normal (z_W = kPlaneZ - ...): the
      // camera looks down, so a deeper cast is a lower point; report both as "behind".
      signed_e.push_back((r.depth(u, v) - z) / kVoxel);
    }
  out.cast_median_abs = median(abs_e);
  out.cast_median_signed = median(signed_e);
  std::vector<double> c_abs, c_signed;
  for (const SurfacePoint& s : integ->extractSurface({})) {
    if (std::abs(s.position.x()) > 0.02 || std::abs(s.position.y()) > 0.02) continue;  // away from the band's rim
    const double behind = (kPlaneZ - double(s.position.z())) / kVoxel;                 // cameras above: lower = behind
    c_abs.push_back(std::abs(behind));
    c_signed.push_back(behind);
  }
  out.cloud_median_abs = median(c_abs);
  out.cloud_median_signed = median(c_signed);
  std::printf(
      "%s noise %.1f voxels: %zu of %zu hit; cast |err| %.3f signed %.3f; cloud |err| %.3f signed %.3f (voxels)\n",
      variantName(variant).c_str(), noise_voxels, out.hit, out.eligible, out.cast_median_abs, out.cast_median_signed,
      out.cloud_median_abs, out.cloud_median_signed);
  return out;
}

/// Independent closed form of the traditional estimator's bias on a plane (THESIS-NOTES
/// note 1: t = min(psi/xi, 1) averaged over every psi >= -xi, weight 1): with depth noise
/// n ~ N(0, sigma), a voxel d voxels in front of the surface sees psi = d + n, so its
/// expected mu is E[min((d + n)/xi, 1) ; d + n >= -xi] / P(d + n >= -xi). Returns the
/// depth [voxels] behind the true surface at which that expectation is zero (midpoint rule
/// and bisection; no code shared with the integrator).
double traditionalZeroCrossingBehind(double sigma_voxels, double xi_voxels) {
  auto expected_numerator = [&](double d) {
    const double a = -xi_voxels - d, b = 12 * sigma_voxels + xi_voxels;
    const int n = 20000;
    const double h = (b - a) / n;
    double acc = 0;
    for (int i = 0; i < n; ++i) {
      const double x = a + (i + 0.5) * h;
      acc += std::min((d + x) / xi_voxels, 1.0) * std::exp(-0.5 * (x / sigma_voxels) * (x / sigma_voxels));
    }
    return acc;
  };
  double lo = -xi_voxels, hi = xi_voxels;  // numerator increases with d
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (lo + hi);
    (expected_numerator(m) > 0 ? hi : lo) = m;
  }
  return -0.5 * (lo + hi);
}

void expectCastMatchesEstimator(Variant variant, double noise_voxels) {
  const NoisyResult c = castNoisy(variant, noise_voxels);
  ASSERT_GT(c.eligible, 3000u);
  EXPECT_GE(double(c.hit), 0.95 * double(c.eligible)) << variantName(variant);
  // proposed drops |psi| > xi on both sides (symmetric: unbiased); traditional's bias is
  // the closed form above (the cameras share one tilt, so every view's psi scale is the same).
  const double expected = variant == Variant::Traditional ? traditionalZeroCrossingBehind(noise_voxels, 3.0) : 0.0;
  std::printf("  expected crossing %.3f voxels behind the surface\n", expected);
  // Tolerance: the first + to - crossing of a noisy field is picked, which pulls the cast
  // towards the camera by up to ~0.16 voxel at sigma = 2-2.8 voxels (proposed -0.15,
  // traditional 0.86 for 1.02 at 2.8); a wrong crossing or interpolation is >= 0.5 voxel.
  EXPECT_NEAR(c.cast_median_signed, expected, 0.25) << variantName(variant);
  // And no less accurate than the extracted cloud (whose points on x/y voxel edges sit on
  // voxel-centre heights, so its median is quantized to ~0.5 voxel here).
  EXPECT_LT(c.cast_median_abs, std::max(c.cloud_median_abs, expected) + 0.2) << variantName(variant);
}

}  // namespace

TEST(RaycastNoisy, ClosedFormBiasOfTheClampedAverage) {
  // Small noise: both truncations are rarely reached, no bias; the bias grows as sigma nears xi.
  EXPECT_NEAR(traditionalZeroCrossingBehind(0.3, 3.0), 0.0, 1e-6);
  EXPECT_NEAR(traditionalZeroCrossingBehind(1.0, 3.0), 0.0041, 5e-4);  // python midpoint rule, 20000 cells
  EXPECT_NEAR(traditionalZeroCrossingBehind(2.0, 3.0), 0.3097, 5e-4);
}
TEST(RaycastNoisy, ProposedUnbiasedAtOneVoxelNoise) { expectCastMatchesEstimator(Variant::Proposed, 1.0); }
TEST(RaycastNoisy, ProposedUnbiasedAtTwoVoxelNoise) { expectCastMatchesEstimator(Variant::Proposed, 2.0); }
TEST(RaycastNoisy, TraditionalAtOneVoxelNoise) { expectCastMatchesEstimator(Variant::Traditional, 1.0); }
TEST(RaycastNoisy, TraditionalAtTwoVoxelNoise) { expectCastMatchesEstimator(Variant::Traditional, 2.0); }
TEST(RaycastNoisy, TraditionalAtNearlyXiNoise) { expectCastMatchesEstimator(Variant::Traditional, 2.8); }
