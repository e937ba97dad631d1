// Issue 18 parts 4, 5: the pixel cuts of the frame preparation counted per reason, the
// common mask (every variant fuses the same pixels), the sensor's depth range and
// incidence cut as the defaults. Every expected count is computed here from the frame's
// construction (a fronto-parallel plane: the incidence of pixel (u, v) is
// atan(|(u - cx, v - cy)| / f) in closed form), not by the preparation code.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;

namespace {

constexpr int kW = 64, kH = 48;
constexpr double kF = 50, kPlaneZ = 0.5;

Intrinsics intrinsics() {
  Intrinsics k;
  k.width = kW, k.height = kH, k.fx = k.fy = kF, k.cx = (kW - 1) / 2.0, k.cy = (kH - 1) / 2.0;
  return k;
}

double incidenceOf(const Intrinsics& k, int u, int v) { return std::atan(std::hypot(u - k.cx, v - k.cy) / kF); }

/// Columns [0, 6): 2.5 m (beyond a 2 m range); [6, 10): 0.05 m (below 0.1 m); [10, 54): the
/// plane z = 0.5 m; [54, 64): no depth except isolated dots at u = 59, v = 0, 8, ... (no
/// neighbour within 3 px along either axis: no normal).
DepthFrame maskFrame() {
  DepthFrame f;
  f.depth = DepthImage(kW, kH, 0.f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      float z = 0.f;
      if (u < 6)
        z = 2.5f;
      else if (u < 10)
        z = 0.05f;
      else if (u < 54)
        z = static_cast<float>(kPlaneZ);
      else if (u == 59 && v % 8 == 0)
        z = static_cast<float>(kPlaneZ);
      f.depth(u, v) = z;
    }
  return f;
}
bool isDot(int u, int v) { return u == 59 && v % 8 == 0; }
bool isPlane(int u) { return u >= 10 && u < 54; }

/// A threshold midway between the two pixel incidences closest to 20 deg (the squared
/// pixel radii are n + 0.5: 330.5 and 331.5), so that no pixel lies within float reach of it.
double thresholdRad() { return std::atan(0.5 * (std::sqrt(330.5) + std::sqrt(331.5)) / kF); }

struct Expected {
  std::uint64_t total = 0, no_depth = 0, below = 0, beyond = 0, no_normal = 0, oblique = 0, used_common = 0,
                used_range_only = 0;
};

Expected expectedCounts(const Intrinsics& k, double max_incidence_rad) {
  Expected e;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      ++e.total;
      if (u < 6) {
        ++e.beyond;
      } else if (u < 10) {
        ++e.below;
      } else if (isPlane(u)) {
        ++e.used_range_only;
        EXPECT_GT(std::abs(incidenceOf(k, u, v) - max_incidence_rad), 1e-5) << u << "," << v;  // no borderline pixel
        if (incidenceOf(k, u, v) > max_incidence_rad)
          ++e.oblique;
        else
          ++e.used_common;
      } else if (isDot(u, v)) {
        ++e.used_range_only;
        ++e.no_normal;
      } else {
        ++e.no_depth;
      }
    }
  return e;
}

fusion::FusionParams baseParams(fusion::Variant variant) {
  fusion::FusionParams p;
  p.variant = variant;
  p.voxel_size_m = 0.01;
  p.truncation_m = 0.03;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, -0.4, 0.3), Eigen::Vector3d(0.5, 0.4, 0.7));
  p.allocation = "sparse";
  return p;
}

std::vector<fusion::Variant> countAndSensorVariants() {
  std::vector<fusion::Variant> out;
  for (auto v : fusion::allVariants()) out.push_back(v);
  if (fusion::variantAvailable(fusion::Variant::Open3DScalable)) out.push_back(fusion::Variant::Open3DScalable);
  return out;
}

fusion::PixelCounts fusedCounts(const fusion::FusionParams& p, const sensor::NoiseModel& noise, const DepthFrame& f) {
  auto integ = fusion::makeIntegrator(p, noise);
  integ->integrate(f, intrinsics());
  return integ->pixelCounts();
}

std::filesystem::path tmpDir() {
  const auto d = std::filesystem::path(PROBGRASP_TEST_TMP) / "pixel_mask";
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(PixelMask, CommonGivesEveryVariantTheSameIndependentlyCountedPixels) {
  const Intrinsics k = intrinsics();
  const double thr = thresholdRad();
  const Expected e = expectedCounts(k, thr);
  ASSERT_GT(e.oblique, 100u);  // the cut bites: the test can fail
  ASSERT_GT(e.used_common, 100u);
  const sensor::ConstantModel noise(0.001);
  const DepthFrame f = maskFrame();
  for (auto mask : {fusion::PixelMask::Common, fusion::PixelMask::Own})
    for (auto variant : countAndSensorVariants()) {
      SCOPED_TRACE(fusion::variantName(variant) + " " + fusion::pixelMaskName(mask));
      fusion::FusionParams p = baseParams(variant);
      p.pixel_mask = mask;
      p.min_depth_m = 0.1, p.max_depth_m = 2.0, p.max_incidence_rad = thr;
      p.limit_sources = {"test", "test", "test"};
      const fusion::PixelCounts c = fusedCounts(p, noise, f);
      EXPECT_EQ(c.total, e.total);
      EXPECT_EQ(c.no_depth, e.no_depth);
      EXPECT_EQ(c.below_min_depth, e.below);
      EXPECT_EQ(c.beyond_max_depth, e.beyond);
      EXPECT_EQ(c.sigma_unusable, 0u);
      // The reasons add up: fused + cut + without depth = every pixel.
      EXPECT_EQ(c.used() + c.rejected() + c.no_depth, c.total);
      EXPECT_EQ(c.rejected(),
                c.below_min_depth + c.beyond_max_depth + c.no_normal + c.beyond_max_incidence + c.sigma_unusable);
      const bool cuts_normals = mask == fusion::PixelMask::Common || fusion::usesSigmaThreshold(variant);
      if (cuts_normals) {
        EXPECT_EQ(c.used(), e.used_common);
        EXPECT_EQ(c.no_normal, e.no_normal);
        EXPECT_EQ(c.beyond_max_incidence, e.oblique);
      } else {
        EXPECT_EQ(c.used(), e.used_range_only);  // today's count-weighted input: the depth range only
        EXPECT_EQ(c.no_normal, 0u);
        EXPECT_EQ(c.beyond_max_incidence, 0u);
      }
      const nlohmann::json j = c.toJson();
      EXPECT_EQ(j.at("used").get<std::uint64_t>(), c.used());
      EXPECT_EQ(j.at("rejected").at("beyond_max_incidence").get<std::uint64_t>(), c.beyond_max_incidence);
    }
}

TEST(PixelMask, CommonMaskedPixelsLeaveNoTraceInTheVolume) {
  // The dots have no normal: with the common mask bylow-const must not touch their voxels
  // (no surface, no free space) — with its own mask it fuses them.
  const sensor::ConstantModel noise(0.001);
  DepthFrame f;
  f.depth = DepthImage(kW, kH, 0.f);
  for (int v = 0; v < kH; v += 8) f.depth(59, v) = static_cast<float>(kPlaneZ);
  for (auto mask : {fusion::PixelMask::Own, fusion::PixelMask::Common}) {
    fusion::FusionParams p = baseParams(fusion::Variant::BylowConst);
    p.pixel_mask = mask;
    auto integ = fusion::makeIntegrator(p, noise);
    integ->integrate(f, intrinsics());
    size_t measured = 0;
    const auto& vol = integ->volume();
    for (int32_t id : vol.sortedBlockIds())
      for (int i = 0; i < fusion::kBlockVoxels; ++i)  // a weight, or mu NaN = marked free
        measured += (vol.channel(id, 1)[i] > 0 || std::isnan(vol.channel(id, 0)[i])) ? 1 : 0;
    if (mask == fusion::PixelMask::Own)
      EXPECT_GT(measured, 0u);
    else
      EXPECT_EQ(measured, 0u);
  }
}

TEST(PixelMask, ParsesItsNamesAndTheConfigKey) {
  EXPECT_EQ(fusion::parsePixelMask("common", "--pixel-mask"), fusion::PixelMask::Common);
  EXPECT_EQ(fusion::parsePixelMask("own", "--pixel-mask"), fusion::PixelMask::Own);
  EXPECT_THROW(fusion::parsePixelMask("shared", "--pixel-mask"), UsageError);
  fusion::FusionParams p;
  fusion::applyFusionConfig(p, {{"pixel_mask", "common"}}, "cfg.yaml");
  EXPECT_EQ(p.pixel_mask, fusion::PixelMask::Common);
  EXPECT_EQ(p.toJson().at("pixel_mask"), "common");
  EXPECT_THROW(fusion::applyFusionConfig(p, {{"pixel_mask", "all"}}, "cfg.yaml"), DataError);
}

TEST(SensorLimits, TheSensorsRangeIsTheDefaultAndItsCutsAreCounted) {
  // Depths 0.05, 2.5, 5 and 12 m under the D435 config (0.1-10 m): 2.5 and 5 m are kept
  // (the old fixed 2 m cut removed them), 0.05 and 12 m are cut, each by its own limit.
  const auto d435 = sensor::resolveNoiseModel("d435", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  ASSERT_TRUE(d435->limits().max_depth_m.has_value());
  DepthFrame f;
  f.depth = DepthImage(kW, kH, 0.f);
  std::uint64_t below = 0, beyond = 0, kept = 0, none = 0;
  const float depths[] = {0.f, 0.05f, 2.5f, 5.f, 12.f};
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const float z = depths[(u * 3 + v) % 5];
      f.depth(u, v) = z;
      if (z == 0.f)
        ++none;
      else if (z < 0.1f)
        ++below;
      else if (z > 10.f)
        ++beyond;
      else
        ++kept;
    }
  fusion::FusionParams p = baseParams(fusion::Variant::BylowConst);
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-4, -3, 2), Eigen::Vector3d(4, 3, 6));
  p.voxel_size_m = 0.05, p.truncation_m = 0.15;
  auto integ = fusion::makeIntegrator(p, *d435);
  integ->integrate(f, intrinsics());
  const fusion::PixelCounts c = integ->pixelCounts();
  EXPECT_EQ(integ->params().max_depth_m, 10.0);
  EXPECT_EQ(integ->params().min_depth_m, 0.1);
  EXPECT_EQ(integ->params().toJson().at("limit_sources").at("max_depth_m"), "sensor d435");
  EXPECT_EQ(c.used(), kept);
  EXPECT_EQ(c.below_min_depth, below);
  EXPECT_EQ(c.beyond_max_depth, beyond);
  EXPECT_EQ(c.no_depth, none);
  ASSERT_GT(kept, 0u);

  // A config that states the range wins over the sensor's.
  fusion::applyFusionConfig(p, {{"max_depth_m", 2.0}}, "fusion.yaml");
  const fusion::FusionParams q = fusion::withSensorLimits(p, *d435);
  EXPECT_EQ(q.max_depth_m, 2.0);
  EXPECT_EQ(q.min_depth_m, 0.1);  // not given: the sensor's
  EXPECT_EQ(q.limit_sources.max_depth, "fusion.yaml");
  EXPECT_EQ(q.limit_sources.min_depth, "sensor d435");
  // A built-in model states nothing: the FusionParams defaults stay.
  const fusion::FusionParams d = fusion::withSensorLimits(fusion::FusionParams{}, sensor::ConstantModel(0.001));
  EXPECT_EQ(d.max_depth_m, fusion::FusionParams{}.max_depth_m);
  EXPECT_EQ(d.limit_sources.max_depth, "default");
  // An empty range (config min above the sensor's max) is refused, naming the field.
  fusion::FusionParams bad;
  fusion::applyFusionConfig(bad, {{"min_depth_m", 12.0}}, "fusion.yaml");
  EXPECT_THROW(fusion::withSensorLimits(bad, *d435), UsageError);
}

TEST(SensorLimits, MaxIncidenceOfTheSensorConfigSetsTheCut) {
  const Intrinsics k = intrinsics();
  const double thr = thresholdRad();
  const Expected e = expectedCounts(k, thr);
  const DepthFrame f = maskFrame();
  for (const double deg : {thr * 180.0 / M_PI, 85.0}) {
    const auto file = tmpDir() / "constant_incidence.yaml";
    char text[256];
    std::snprintf(text, sizeof text,
                  "model: constant\nsigma_m: 0.001\nmax_incidence_deg: %.17g\nmin_depth_m: 0.1\nmax_depth_m: 2.0\n",
                  deg);
    std::ofstream(file) << text;
    const auto noise = sensor::loadNoiseModel(file.string());
    fusion::FusionParams p = baseParams(fusion::Variant::SensorModel);
    const fusion::PixelCounts c = fusedCounts(p, *noise, f);
    EXPECT_EQ(c.beyond_max_depth, e.beyond);  // the range of the sensor file
    EXPECT_EQ(c.below_min_depth, e.below);
    if (deg < 80) {
      EXPECT_EQ(c.beyond_max_incidence, e.oblique);
      EXPECT_EQ(c.used(), e.used_common);
    } else {
      EXPECT_EQ(c.beyond_max_incidence, 0u);  // the frame's steepest pixel is at 38 deg
      EXPECT_EQ(c.used(), e.used_common + e.oblique);
    }
  }
}
