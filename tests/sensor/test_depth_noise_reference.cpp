// applyDepthNoise against a one-pixel-at-a-time reference written from depth_noise.hpp's
// documentation (steps 1-6 and the counter-based random numbers), bit for bit, on a view
// with discontinuities, no-hit pixels, grazing pixels and three material classes; and the
// D435 (Ahn) noise statistics at several depths and incidence angles against eq 41.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/sensor/depth_noise.hpp"

using namespace probgrasp;
using namespace probgrasp::sensor;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Intrinsics makeK(int w, int h) {
  Intrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = 307.5;
  k.cx = (w - 1) / 2.0;
  k.cy = (h - 1) / 2.0;
  k.depth_unit_m = 1e-4;
  return k;
}

// A background plane whose incidence grows with the column (0 .. 88 deg, beyond the 85 deg
// limit at the right), a foreground box (0.35 m) with a step inside it, a hole (no hit).
RenderedView testView(const Intrinsics& k) {
  RenderedView r;
  r.depth = DepthImage(k.width, k.height, 0.0f);
  r.normal_C = NormalImage(k.width, k.height, Eigen::Vector3f(0, 0, -1));
  r.object_id = Image<std::int32_t>(k.width, k.height, 0);
  r.incidence_rad = Image<float>(k.width, k.height, 0.0f);
  r.material = Image<std::int32_t>(k.width, k.height, 0);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double theta = 88.0 * kDeg * u / (k.width - 1);
      r.depth(u, v) = static_cast<float>(0.55 + 0.0015 * u + 0.0004 * v);
      r.incidence_rad(u, v) = static_cast<float>(theta);
      r.material(u, v) = (u / 7 + v / 5) % 3;
      if (u > 20 && u < 50 && v > 10 && v < 40) {
        r.depth(u, v) = static_cast<float>(u < 35 ? 0.35 : 0.352 + 0.01 * (v > 25));
        r.incidence_rad(u, v) = static_cast<float>(30 * kDeg);
      }
      if (u > 55 && u < 62 && v > 45 && v < 52) r.depth(u, v) = 0.0f;
    }
  return r;
}

// Depths that jitter by up to +-4 mm around a plane and incidences that jump between 0 and
// 86 deg, so that many neighbours lie near the discontinuity threshold of step 3.
RenderedView jitterView(const Intrinsics& k) {
  RenderedView r = testView(k);
  std::uint64_t x = 99;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      x = splitmix64(x);
      const double a = static_cast<double>(x >> 11) * 0x1.0p-53;
      x = splitmix64(x);
      const double b = static_cast<double>(x >> 11) * 0x1.0p-53;
      r.depth(u, v) = static_cast<float>(0.5 + 0.008 * (a - 0.5));
      r.incidence_rad(u, v) = static_cast<float>(86.0 * kDeg * b);
    }
  return r;
}

DepthNoiseParams allSteps(int width_px) {
  DepthNoiseParams p;
  p.edges.width_px = width_px;
  p.edges.probability = 0.8;
  p.max_sigma_m = 0.05;
  p.min_depth_m = 0.2;
  p.max_depth_m = 0.9;
  MaterialNoise a{"abs", 0.0007};
  MaterialNoise b{"shiny", 0.0, 0.0, 0.1, 0.3, 15 * kDeg};
  MaterialNoise c{"rel", 0.0002, 0.8};
  p.materials = {a, b, c};
  return p;
}

// --- the reference, from the header's text ---
double refUniform(std::uint64_t key, std::uint64_t slot) {
  return static_cast<double>(splitmix64(key + slot * 0x9E3779B97F4A7C15ULL) >> 11) * 0x1.0p-53;
}
double refNormal(std::uint64_t key, std::uint64_t slot) {
  double u1 = refUniform(key, slot);
  if (u1 <= 0.0) u1 = 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * refUniform(key, slot + 1));
}

DepthImage reference(const RenderedView& view, const Intrinsics& k, const NoiseModel& model, const DepthNoiseParams& p,
                     std::uint64_t seed, std::uint64_t stream) {
  DepthImage out(k.width, k.height, 0.0f);
  const std::uint64_t frame_key = deriveSeed(seed, stream);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double z0 = view.depth(u, v), theta = view.incidence_rad(u, v);
      if (!(z0 > 0.0) || !(theta <= p.max_incidence_rad)) continue;
      const std::uint64_t key = deriveSeed(frame_key, static_cast<std::uint64_t>(v) * k.width + u);
      double z = z0;
      if (p.edges.enabled && p.edges.max_weight > 0.0) {
        const double slope = z0 / std::min(k.fx, k.fy) * std::tan(std::min(theta, p.max_incidence_rad));
        int best_d = 0;
        double best_jump = 0, other = 0;
        for (int dv = -p.edges.width_px; dv <= p.edges.width_px; ++dv)
          for (int du = -p.edges.width_px; du <= p.edges.width_px; ++du) {
            if ((du == 0 && dv == 0) || !view.depth.contains(u + du, v + dv)) continue;
            const double zn = view.depth(u + du, v + dv);
            const int d = std::max(std::abs(du), std::abs(dv));
            const double jump = std::abs(zn - z0);
            if (zn <= 0.0 || jump <= p.edges.jump_m + p.edges.slope_factor * d * slope) continue;
            if (best_d == 0 || d < best_d || (d == best_d && jump > best_jump)) {
              best_d = d;
              best_jump = jump;
              other = zn;
            }
          }
        if (best_d > 0 && refUniform(key, 0) < p.edges.probability) {
          const double wgt = refUniform(key, 1) * p.edges.max_weight *
                             (static_cast<double>(p.edges.width_px - best_d + 1) / p.edges.width_px);
          z = (1.0 - wgt) * z0 + wgt * other;
        }
      }
      double tau = 0;
      if (p.material_noise) {
        const MaterialNoise& m = p.materials.at(static_cast<size_t>(view.material(u, v)));
        if (refUniform(key, 2) < m.dropout(theta)) continue;
        tau = m.tau_abs_m + (m.tau_rel != 0.0 ? m.tau_rel * model.sigma(z, 0.0) : 0.0);
      }
      const double sigma = p.gaussian ? model.sigma(z, theta) : 0.0;
      const double s = std::sqrt(sigma * sigma + tau * tau);
      if (p.max_sigma_m > 0.0 && s > p.max_sigma_m) continue;
      if (s > 0.0) z += s * refNormal(key, 3);
      if (!(z >= p.min_depth_m && z <= p.max_depth_m) || !(z > 0.0)) continue;
      if (p.quantize) {
        const double counts = std::nearbyint(z / k.depth_unit_m);
        if (counts < 1.0 || counts > 65535.0) continue;
        z = counts * k.depth_unit_m;
      }
      out(u, v) = static_cast<float>(z);
    }
  return out;
}

}  // namespace

TEST(DepthNoiseReference, EqualsTheOnePixelReferenceBitForBit) {
  const Intrinsics k = makeK(81, 61);  // odd sizes: the batched sigma's scalar tail
  const RenderedView view = testView(k);
  {
    // Near-threshold neighbours: the edge maps and the noisy images agree.
    const RenderedView jitter = jitterView(k);
    for (int width : {1, 2}) {
      const DepthNoiseParams p = allSteps(width);
      const DepthImage got = applyDepthNoise(jitter, k, ConstantModel(0.001), p, 3, 1);
      const DepthImage want = reference(jitter, k, ConstantModel(0.001), p, 3, 1);
      EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)), 0) << width;
      const Image<std::uint8_t> map = edgeDistanceMap(jitter, k, p);
      size_t edges = 0;
      for (auto e : map.pixels()) edges += e > 0;
      EXPECT_GT(edges, map.size() / 10) << width;
      EXPECT_LT(edges, map.size() * 9 / 10) << width;
    }
  }
  const AhnD435Model d435;
  const EnsensoModel ensenso;
  const ConstantModel constant(0.002);
  for (const NoiseModel* model : {static_cast<const NoiseModel*>(&d435), static_cast<const NoiseModel*>(&ensenso),
                                  static_cast<const NoiseModel*>(&constant)})
    for (int width : {1, 2})
      for (bool material : {true, false})
        for (int threads : {1, 2}) {
          SCOPED_TRACE(model->name() + " width " + std::to_string(width) + " material " + std::to_string(material) +
                       " threads " + std::to_string(threads));
          DepthNoiseParams p = allSteps(width);
          p.material_noise = material;
          setThreadCount(threads);
          const DepthImage got = applyDepthNoise(view, k, *model, p, 17, 5);
          setThreadCount(0);
          const DepthImage want = reference(view, k, *model, p, 17, 5);
          ASSERT_EQ(got.size(), want.size());
          EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)), 0);
          // The view exercises every step: valid, dropped and mixed pixels all occur.
          size_t valid = 0, mixed = 0;
          for (int v = 0; v < k.height; ++v)
            for (int u = 0; u < k.width; ++u) {
              valid += got(u, v) > 0.0f;
              mixed += got(u, v) > 0.36f && got(u, v) < 0.5f;
            }
          EXPECT_GT(valid, got.size() / 2);
          EXPECT_LT(valid, got.size() - 200);
          EXPECT_GT(mixed, 10u);
        }
}

// Eq 41 with THESIS-NOTES note 4's z, written out: sigma = c0 + c1 z + c2 z^2 + k z^1.5
// theta / (pi/2 - theta)^2 with Ahn's coefficients. Per (z, theta): the sample mean within
// 5 standard errors of 0, the sample sd within 5 standard errors of sigma, and the share
// beyond 2 sigma (4.55 % for a normal) within 5 binomial standard errors.
TEST(DepthNoiseReference, D435StatisticsFollowEq41AtSeveralDepthsAndAngles) {
  const Intrinsics k = makeK(320, 240);
  const AhnD435Model model;
  DepthNoiseParams p;
  p.quantize = false;
  p.edges.enabled = false;
  p.materials = {MaterialNoise{"plain"}};
  for (double z : {0.25, 0.45, 0.8})
    for (double theta_deg : {0.0, 30.0, 50.0, 65.0}) {  // >= 8 sigma from z = 0
      SCOPED_TRACE(std::to_string(z) + " m, " + std::to_string(theta_deg) + " deg");
      const double theta = theta_deg * kDeg;
      const double sigma = 0.001063 + 0.0007278 * z + 0.003949 * z * z +
                           0.022 * std::pow(z, 1.5) * theta / ((kPi / 2 - theta) * (kPi / 2 - theta));
      RenderedView view;
      view.depth = DepthImage(k.width, k.height, static_cast<float>(z));
      view.normal_C = NormalImage(k.width, k.height, Eigen::Vector3f(0, 0, -1));
      view.object_id = Image<std::int32_t>(k.width, k.height, 1);
      view.incidence_rad = Image<float>(k.width, k.height, static_cast<float>(theta));
      view.material = Image<std::int32_t>(k.width, k.height, 0);
      const DepthImage d = applyDepthNoise(view, k, model, p, 23, static_cast<std::uint64_t>(theta_deg));
      const double z_f = static_cast<float>(z);
      double sum = 0, sum2 = 0, beyond2 = 0, n = 0;
      for (float x : d.pixels()) {
        ASSERT_GT(x, 0.0f);
        const double e = x - z_f;
        sum += e;
        sum2 += e * e;
        beyond2 += std::abs(e) > 2 * sigma;
        n += 1;
      }
      const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
      EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(n));
      EXPECT_NEAR(sd, sigma, 5 * sigma / std::sqrt(2 * n) + 1e-7);  // + float storage
      EXPECT_NEAR(beyond2 / n, 0.0455, 5 * std::sqrt(0.0455 * 0.9545 / n));
    }
}
