// Eq 67-68 and the count gains against hand computation; eq 69 and 71 by hand and against
// the thesis's latitude/longitude form of eq 71.
#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/explore/gain.hpp"
#include "probgrasp/explore/utility.hpp"

using namespace probgrasp;
using namespace probgrasp::explore;

namespace {
constexpr double kPi = 3.14159265358979323846;
fusion::VoxelValue voxel(float mu, float W) { return {mu, W, 0.f, 0.f}; }
}  // namespace

TEST(Gain, Eq68EntropyByHand) {
  EXPECT_NEAR(gaussianEntropy(1.0), 1.4189385332046727, 1e-15);  // 1/2 ln(2 pi) + 1/2
  // W = 4 with the prior sigma0^2 = 1: sigma^2 = 1 / 5, H = 1/2 ln(1.2566371) + 1/2 = 0.6142196
  EXPECT_NEAR(voxelGainValue(GainKind::AverageEntropy, voxel(0.3f, 4.f), 1.0), 0.5 * std::log(2 * kPi / 5) + 0.5,
              1e-12);
  EXPECT_NEAR(voxelGainValue(GainKind::AverageEntropy, voxel(0.3f, 4.f), 1.0), 0.6142196, 1e-6);
  // A wide prior leaves eq 68's 1/W: W = 4, sigma0^2 = 1e12: H = 1/2 ln(pi / 2) + 1/2 = 0.7257913526
  EXPECT_NEAR(voxelGainValue(GainKind::SummedEntropy, voxel(-0.3f, 4.f), 1e12), 0.7257913526447274, 1e-9);
  // Unknown: the prior variance 1.81: 1/2 ln(2 pi 1.81) + 1/2 = 1/2 ln(11.3725654) + 1/2 = 1.7156020
  EXPECT_NEAR(voxelGainValue(GainKind::AverageEntropy, voxel(0.f, 0.f), 1.81), 0.5 * std::log(2 * kPi * 1.81) + 0.5,
              1e-15);
  EXPECT_NEAR(voxelGainValue(GainKind::AverageEntropy, voxel(0.f, 0.f), 1.81), 1.7156020, 1e-6);
  // Differential entropy is negative for W + 1 > 2 pi e = 17.08.
  EXPECT_LT(voxelGainValue(GainKind::AverageEntropy, voxel(0.1f, 16.2f), 1.0), 0.0);
  EXPECT_GT(voxelGainValue(GainKind::AverageEntropy, voxel(0.1f, 16.0f), 1.0), 0.0);
}

TEST(Gain, CountGainsByState) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(voxelGainValue(GainKind::RearSide, voxel(-0.3f, 2.f), 1.0), 1.0);
  EXPECT_EQ(voxelGainValue(GainKind::RearSide, voxel(0.3f, 2.f), 1.0), 0.0);
  EXPECT_EQ(voxelGainValue(GainKind::RearSide, voxel(-0.3f, 0.f), 1.0), 0.0);  // unknown is not "behind the surface"
  EXPECT_EQ(voxelGainValue(GainKind::UnknownCount, voxel(0.f, 0.f), 1.0), 1.0);
  EXPECT_EQ(voxelGainValue(GainKind::UnknownCount, voxel(-0.3f, 2.f), 1.0), 0.0);
  for (GainKind k : {GainKind::AverageEntropy, GainKind::SummedEntropy, GainKind::RearSide, GainKind::UnknownCount})
    EXPECT_EQ(voxelGainValue(k, voxel(nan, 0.f), 1.0), 0.0);
}

TEST(Gain, Eq67CombinesAndNamesParse) {
  EXPECT_DOUBLE_EQ(combineGain(GainKind::AverageEntropy, 6.0, 4), 1.5);
  EXPECT_DOUBLE_EQ(combineGain(GainKind::AverageEntropy, 0.0, 0), 0.0);
  EXPECT_DOUBLE_EQ(combineGain(GainKind::SummedEntropy, 6.0, 4), 6.0);
  EXPECT_DOUBLE_EQ(combineGain(GainKind::RearSide, 3.0, 4), 3.0);
  for (GainKind k : {GainKind::AverageEntropy, GainKind::SummedEntropy, GainKind::RearSide, GainKind::UnknownCount})
    EXPECT_EQ(parseGainKind(gainName(k)), k);
  EXPECT_THROW(parseGainKind("entropy"), UsageError);
}

TEST(Gain, PosteriorVarianceAndMeaning) {
  EXPECT_DOUBLE_EQ(posteriorVariance(0.0, 1.81), 1.81);
  EXPECT_DOUBLE_EQ(posteriorVariance(4.0, 1.0), 0.2);          // 1 / (4 + 1)
  EXPECT_DOUBLE_EQ(posteriorVariance(0.02, 1.0), 1.0 / 1.02);  // a grazing D435 measurement: about the prior
  // More weight, less entropy, and unknown is the most uncertain.
  EXPECT_GT(voxelGainValue(GainKind::AverageEntropy, voxel(0.f, 0.f), 1.0),
            voxelGainValue(GainKind::AverageEntropy, voxel(0.2f, 0.01f), 1.0));
  // The meaning names the variance for proposed and the weight count for the others.
  EXPECT_NE(gainMeaning(GainKind::AverageEntropy, fusion::Variant::Proposed).find("posterior variance"),
            std::string::npos);
  EXPECT_NE(gainMeaning(GainKind::AverageEntropy, fusion::Variant::BylowConst).find("no variance meaning"),
            std::string::npos);
}

TEST(Utility, Eq71GreatCircleByHand) {
  const Eigen::Vector3d c(0.5, 0, 0.1);
  EXPECT_NEAR(greatCircleCost(c, c + Eigen::Vector3d(1, 0, 0), c + Eigen::Vector3d(0, 2, 0)), kPi / 2, 1e-15);
  EXPECT_NEAR(greatCircleCost(c, c + Eigen::Vector3d(1, 1, 1), c + Eigen::Vector3d(3, 3, 3)), 0.0,
              1e-15);  // radius ignored
  EXPECT_NEAR(greatCircleCost(c, c + Eigen::Vector3d(0, 0, 1), c + Eigen::Vector3d(0, 0, -0.2)), kPi, 1e-15);
  EXPECT_EQ(greatCircleCost(c, c, c + Eigen::Vector3d(1, 0, 0)), 0.0);
}

TEST(Utility, Eq71MatchesTheLatitudeLongitudeForm) {
  // Eq 71 as printed, with latitudes phi (elevation above the equator) and longitudes lambda:
  // acos(sin phi1 sin phi2 + cos phi1 cos phi2 cos(dlambda)).
  Rng rng = makeRng(3);
  for (int i = 0; i < 100; ++i) {
    const double la1 = uniform(rng, -1.5, 1.5), la2 = uniform(rng, -1.5, 1.5);
    const double lo1 = uniform(rng, -3, 3), lo2 = uniform(rng, -3, 3);
    auto dir = [](double lat, double lon) {
      return Eigen::Vector3d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
    };
    const double printed = std::acos(std::clamp(
        std::sin(la1) * std::sin(la2) + std::cos(la1) * std::cos(la2) * std::cos(std::abs(lo1 - lo2)), -1.0, 1.0));
    EXPECT_NEAR(greatCircleCost(Eigen::Vector3d::Zero(), 0.7 * dir(la1, lo1), 1.3 * dir(la2, lo2)), printed, 1e-7);
  }
}

TEST(Utility, Eq69ByHand) {
  // gains {1, 3}, costs {0, 2}, gamma 0.05: U0 = 0.95 * 1/4 - 0.05 * 0 = 0.2375,
  // U1 = 0.95 * 3/4 - 0.05 * 2/2 = 0.6625.
  const auto u = utilities({1.0, 3.0}, {0.0, 2.0}, 0.05);
  EXPECT_NEAR(u[0], 0.2375, 1e-15);
  EXPECT_NEAR(u[1], 0.6625, 1e-15);
  // All-zero terms contribute nothing.
  const auto z = utilities({0.0, 0.0}, {1.0, 3.0}, 0.5);
  EXPECT_NEAR(z[0], -0.125, 1e-15);
  EXPECT_NEAR(z[1], -0.375, 1e-15);
  // Negative entropies keep their order (normalised by sum |H|).
  const auto n = utilities({-1.0, -0.5}, {0.0, 0.0}, 0.05);
  EXPECT_GT(n[1], n[0]);
  EXPECT_THROW(utilities({1.0}, {1.0}, 1.5), UsageError);
}
