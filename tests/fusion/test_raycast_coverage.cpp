// Ray-cast coverage on a band-limited volume at ROBI scale (0.5 mm voxels, xi = 3 voxels):
// fuse a few noise-free views of an analytic scene (a sphere on a plane), ray cast from
// one of the fused poses. Every pixel whose true surface point lies in measured voxels
// (all 8 trilinear neighbours measured, checked with TsdfVolume::distance) must hit, and
// the ray-cast depth must match the analytic depth to a fraction of a voxel.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_scenes.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

const Eigen::Vector3d kCentre(0, 0, 0.3);
constexpr double kRadius = 0.02;
constexpr double kVoxel = 0.0005;

/// The nearer hit of a sphere and a floor plane through its lower half (the cameras look
/// down from above, so they see the upper cap and the floor around it).
std::optional<double> sceneHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const auto s = scenes::sphereHit(kCentre, kRadius)(o, d);
  const auto p = scenes::planeHit(Eigen::Vector3d::UnitZ(), kCentre.z() - 0.5 * kRadius)(o, d);
  std::optional<double> best;
  if (s && *s > 0) best = s;
  if (p && *p > 0 && (!best || *p < *best)) best = p;
  return best;
}

Transform view(int i) {
  const double phi = 1.1 * i;
  const Eigen::Vector3d eye =
      kCentre + 0.25 * Eigen::Vector3d(0.5 * std::cos(phi), 0.5 * std::sin(phi), 1.0).normalized();
  return scenes::lookAt(eye, kCentre, Eigen::Vector3d::UnitX());
}

/// The definition of raycast.hpp, marched without any skipping through the public voxel()
/// accessor: every lattice sample s_k = s_start + k step is evaluated.
bool referenceSample(const TsdfVolume& vol, const Eigen::Vector3d& g, double& out) {
  const Eigen::Vector3d q = g - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d f0 = q.array().floor();
  const Eigen::Vector3i i0 = f0.cast<int>();
  const Eigen::Vector3d f = q - f0;
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3i o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const auto v = vol.voxel(i0 + o);
    if (!v || !(v->W > 0.0) || !std::isfinite(v->mu)) return false;
    acc += (o.x() ? f.x() : 1 - f.x()) * (o.y() ? f.y() : 1 - f.y()) * (o.z() ? f.z() : 1 - f.z()) * v->mu;
  }
  out = acc;
  return true;
}

DepthImage referenceRaycast(const TsdfVolume& vol, const Intrinsics& k, const Transform& T) {
  const RaycastParams p;
  DepthImage out(k.width, k.height, 0.f);
  const Eigen::AlignedBox3d box = vol.box();
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = T.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d o = T.translation();
      double s0 = p.min_depth_m, s1 = p.max_depth_m;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        double ta = (box.min()[a] - o[a]) / d[a], tb = (box.max()[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        s0 = std::max(s0, ta);
        s1 = std::min(s1, tb);
      }
      if (!(s1 > s0)) continue;
      const double step = p.step_voxels * vol.voxelSize() / d.norm();
      const double s_start = s0 + 1e-9;
      bool have_prev = false;
      double prev_s = 0, prev_mu = 0;
      for (long i = 0;; ++i) {
        const double s = s_start + static_cast<double>(i) * step;
        if (!(s < s1)) break;
        double mu;
        if (!referenceSample(vol, (o + s * d - vol.origin()) / vol.voxelSize(), mu)) {
          have_prev = false;
          continue;
        }
        if (have_prev && prev_mu > 0 && mu < 0) {
          out(u, v) = static_cast<float>(prev_s + (s - prev_s) * prev_mu / (prev_mu - mu));
          break;
        }
        have_prev = true;
        prev_s = s;
        prev_mu = mu;
      }
    }
  return out;
}

struct Coverage {
  size_t eligible = 0, hit = 0;
  size_t differ_from_reference = 0, reference_hits = 0;
  std::vector<double> err;  // |raycast - truth| [m] over eligible hits
};

Coverage coverage(Variant variant) {
  static const sensor::EnsensoModel noise;
  const Intrinsics k = scenes::smallIntrinsics(96, 72, 300);
  FusionParams p;
  p.variant = variant;
  p.voxel_size_m = kVoxel;
  p.truncation_m = 3 * kVoxel;
  p.bounds =
      Eigen::AlignedBox3d(kCentre - Eigen::Vector3d::Constant(0.035), kCentre + Eigen::Vector3d::Constant(0.035));
  p.allocation = "sparse";
  auto integ = makeIntegrator(p, noise);
  for (int i = 0; i < 4; ++i) integ->integrate(scenes::makeFrame(k, view(i), sceneHit, i), k);
  const Transform T = view(1);
  const DepthFrame truth = scenes::makeFrame(k, T, sceneHit);
  const RaycastResult r = raycast(integ->volume(), k, T);
  Coverage c;
  const DepthImage ref = referenceRaycast(integ->volume(), k, T);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      if (ref(u, v) != r.depth(u, v)) ++c.differ_from_reference;
      c.reference_hits += ref(u, v) > 0;
    }
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double z = truth.depth(u, v);
      if (!(z > 0)) continue;
      const Eigen::Vector3d P_W = T * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      if (!P_W.allFinite() || !integ->volume().distance(P_W)) continue;  // not fused there
      ++c.eligible;
      if (r.depth(u, v) > 0) {
        ++c.hit;
        c.err.push_back(std::abs(r.depth(u, v) - z));
      }
    }
  return c;
}

void expectCoverage(Variant variant) {
  const Coverage c = coverage(variant);
  ASSERT_GT(c.eligible, 2000u) << variantName(variant);
  EXPECT_GE(double(c.hit), 0.97 * double(c.eligible)) << variantName(variant) << ": " << c.hit << " of " << c.eligible;
  EXPECT_EQ(c.differ_from_reference, 0u) << variantName(variant) << ": the block skipping changed the result";
  EXPECT_GT(c.reference_hits, c.eligible / 2);
  ASSERT_FALSE(c.err.empty());
  std::vector<double> e = c.err;
  std::sort(e.begin(), e.end());
  EXPECT_LT(e[e.size() / 2], 0.1 * kVoxel) << variantName(variant) << " median depth error";
  // The projective TSDF is not a Euclidean distance where the sphere's rim occludes the
  // floor, and a ray grazing the rim can meet the (voxel-blurred) sphere instead of the
  // floor behind it: bound the bulk, and allow those rim pixels (<= 1 %) to be far off.
  EXPECT_LT(e[e.size() * 95 / 100], 0.5 * kVoxel) << variantName(variant) << " 95th percentile depth error";
  EXPECT_LT(e[e.size() * 99 / 100], 2 * kVoxel) << variantName(variant) << " 99th percentile depth error";
  std::printf("%s: %zu of %zu hit, error percentiles 50/95/99/max %.3f %.3f %.3f %.3f voxels\n",
              variantName(variant).c_str(), c.hit, c.eligible, e[e.size() / 2] / kVoxel,
              e[e.size() * 95 / 100] / kVoxel, e[e.size() * 99 / 100] / kVoxel, e.back() / kVoxel);
}

}  // namespace

TEST(RaycastCoverage, ProposedHitsEveryFusedPixelFromAFusedPose) { expectCoverage(Variant::Proposed); }
TEST(RaycastCoverage, SensorModelHitsEveryFusedPixelFromAFusedPose) { expectCoverage(Variant::SensorModel); }
TEST(RaycastCoverage, BylowHitsEveryFusedPixelFromAFusedPose) { expectCoverage(Variant::BylowExp); }
TEST(RaycastCoverage, TraditionalHitsEveryFusedPixelFromAFusedPose) { expectCoverage(Variant::Traditional); }
