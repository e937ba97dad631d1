// The renderer's private fast paths against the plain Eigen code they replaced: the
// tabulated ray directions must equal Eigen's R * d_C bit for bit, and the shading lanes
// (scalar, SSE2, and AVX2 where the CPU has it) must each reproduce the per-pixel Eigen computation
// bit for bit -- synth:bin output bytes depend on it. The acos polynomial is also checked
// against std::acos. (The shading outputs are floats, whose rounding hides most last-bit
// differences of the double arithmetic; bench/geometry/render_digest compares whole renders.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "renderer_lanes.hpp"
#include "renderer_rays.hpp"

namespace probgrasp::geometry::detail {
namespace {

Transform randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Transform T = Transform::Identity();
  T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return T;
}

std::uint64_t bitsOf(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
std::uint32_t bitsOf(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

TEST(RendererLanes, TabulatedDirectionsAreEigensProductBitForBit) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Intrinsics k;
    k.width = 37 + trial;
    k.height = 29 + trial;
    k.fx = 40 + 3.7 * trial;
    k.fy = k.fx * 1.013;
    k.cx = k.width / 2.0 - 0.31;
    k.cy = k.height / 2.0 + 0.17;
    const Transform T = randomPose(rng);
    const FrameRays f(k, T, 10.0);
    const Eigen::Matrix3d R = T.linear();
    for (int v = 0; v < k.height + FrameRays::kPad; ++v) {
      for (int u = 0; u < k.width + FrameRays::kPad; ++u) {
        const Eigen::Vector3d d_C((u - k.cx) * (1.0 / k.fx), (v - k.cy) * (1.0 / k.fy), 1.0);
        const Eigen::Vector3d expected = R * d_C;
        double d[3];
        f.directionW(u, v, d);
        for (int c = 0; c < 3; ++c) ASSERT_EQ(bitsOf(d[c]), bitsOf(expected[c])) << u << " " << v << " " << c;
      }
    }
  }
}

/// The per-pixel shading as the renderer computed it before the SIMD lanes (Eigen).
struct Reference {
  float depth, incidence;
  Eigen::Vector3f normal;
  bool keep;
};
Reference shadeWithEigen(const Eigen::Matrix3d& R, const Eigen::Vector3d& o, double max_depth, const Eigen::Vector3d& n,
                         double pd, float t, const Eigen::Vector3d& d_C) {
  const Eigen::Vector3d d_W = R * d_C;
  const double denom = n.dot(d_W);
  double z = t;
  if (std::abs(denom) > 1e-12) z = (pd - n.dot(o)) / denom;
  Reference r{0.0f, 0.0f, Eigen::Vector3f::Zero(), false};
  if (!(z > 0) || z > max_depth) return r;
  Eigen::Vector3d n_C = R.transpose() * n;
  if (n_C.dot(d_C) > 0) n_C = -n_C;
  const double c = std::min(1.0, std::abs(denom) / d_C.norm());
  const double p =
      ((((((-0.0012624911 * c + 0.0066700901) * c - 0.0170881256) * c + 0.0308918810) * c - 0.0501743046) * c +
        0.0889789874) *
           c -
       0.2145988016) *
          c +
      1.5707963050;
  r.depth = static_cast<float>(z);
  r.normal = n_C.cast<float>();
  r.incidence = static_cast<float>(std::sqrt(1.0 - c) * p);
  r.keep = true;
  return r;
}

/// Every instruction set this CPU and build can run, scalar first.
std::vector<SimdLevel> levels() {
  std::vector<SimdLevel> l{SimdLevel::Scalar};
  if (cpuSimdLevel() >= SimdLevel::Sse2) l.push_back(SimdLevel::Sse2);
#if PROBGRASP_SIMD_AVX2_TU
  if (cpuSimdLevel() >= SimdLevel::Avx2) l.push_back(SimdLevel::Avx2);
#endif
  return l;
}

TEST(RendererLanes, SimdShadingIsTheEigenComputationBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), px(-0.7, 0.7), depth(-0.5, 3.0);
  long kept = 0, grazing = 0, checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Transform T = randomPose(rng);
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d o = T.translation();
    LaneFrame lf;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) lf.R[i][j] = R(i, j);
      lf.o[i] = o[i];
    }
    lf.max_depth = 2.0;
    LaneInputs in;
    Eigen::Vector3d d_C[kLanes], n[kLanes];
    for (int i = 0; i < kLanes; ++i) {
      d_C[i] = Eigen::Vector3d(px(rng), px(rng), 1.0);
      const Eigen::Vector3d d_W = R * d_C[i];
      n[i] = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      if (i % 5 == 0) n[i] = (n[i] - n[i].dot(d_W) / d_W.squaredNorm() * d_W).normalized();  // (near-)grazing
      // A plane through the point at the drawn depth (negative and beyond max_depth too).
      const double pd = n[i].dot(o + depth(rng) * d_W);
      in.n0[i] = n[i].x();
      in.n1[i] = n[i].y();
      in.n2[i] = n[i].z();
      in.pd[i] = pd;
      in.t[i] = static_cast<float>(depth(rng));
      in.dx[i] = d_W.x();
      in.dy[i] = d_W.y();
      in.dz[i] = d_W.z();
      in.x_C[i] = d_C[i].x();
      in.y_C[i] = d_C[i].y();
      in.x_sq[i] = d_C[i].x() * d_C[i].x();
      in.y_sq[i] = d_C[i].y() * d_C[i].y();
    }
    const std::vector<SimdLevel> paths = levels();
    std::vector<LaneOutputs> outs(paths.size());
    for (size_t p = 0; p < paths.size(); ++p) shadeLanesFor(paths[p])(lf, in, kLanes, outs[p]);
    for (int i = 0; i < kLanes; ++i) {
      const Reference r = shadeWithEigen(R, o, lf.max_depth, n[i], in.pd[i], static_cast<float>(in.t[i]), d_C[i]);
      for (size_t p = 0; p < paths.size(); ++p) {
        const LaneOutputs* out = &outs[p];
        const std::string at = simdLevelName(paths[p]) + " " + std::to_string(trial) + " " + std::to_string(i);
        ASSERT_EQ(bitsOf(out->keep[i]) != 0, r.keep) << at;
        ASSERT_EQ(bitsOf(out->depth[i]), bitsOf(r.depth)) << at;
        ASSERT_EQ(bitsOf(out->n0[i]), bitsOf(r.normal.x())) << at;
        ASSERT_EQ(bitsOf(out->n1[i]), bitsOf(r.normal.y())) << at;
        ASSERT_EQ(bitsOf(out->n2[i]), bitsOf(r.normal.z())) << at;
        ASSERT_EQ(bitsOf(out->incidence[i]), bitsOf(r.incidence)) << at;
      }
      if (r.keep) {
        ++kept;
        // Independent check of the polynomial: the angle between the ray and the normal.
        const Eigen::Vector3d n_C = R.transpose() * n[i];
        const double exact = std::acos(std::min(1.0, std::abs(n_C.dot(d_C[i])) / d_C[i].norm()));
        EXPECT_NEAR(r.incidence, exact, 2.2e-8 + 2e-7 * exact);
      }
      grazing += std::abs(n[i].dot(R * d_C[i])) <= 1e-12;
      ++checked;
    }
  }
  // The inputs exercise both sides of every branch of the old code.
  EXPECT_GT(kept, checked / 4);
  EXPECT_LT(kept, checked * 3 / 4);
  EXPECT_GT(grazing, 0);
}

}  // namespace
}  // namespace probgrasp::geometry::detail
