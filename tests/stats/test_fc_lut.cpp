// The force-closure table (eq 98-106, note 16) against an independent deterministic
// quadrature of the projected normal density (projected_normal_quadrature.hpp) and the
// golden values of tests/data/golden; limits, monotonicity, look-up, file format, the pair product.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/stats/fc_lut.hpp"
#include "projected_normal_quadrature.hpp"
#include "repo_data.hpp"

using namespace probgrasp;
using namespace probgrasp::stats;
using probgrasp::stats::testing::capProbability;
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kThetaF = 25.0 * kPi / 180.0;

// The full-size default table (90 x 200 nodes, 100000 trials per node), built once.
const FcLut& defaultTable() {
  static const FcLut lut = FcLut::build(FcLutParams{});
  return lut;
}

fs::path tmpDir() {
  fs::path d = fs::path(PROBGRASP_TEST_TMP) / "stats";
  fs::create_directories(d);
  return d;
}

nlohmann::json golden() { return probgrasp::test_support::goldenJson("fc_probability.json"); }
}  // namespace

TEST(ProjectedNormalQuadrature, IsNormalizedAndHasTheUniformLimit) {
  // The whole sphere (theta_f = pi) carries probability 1 for any mean.
  for (double r : {0.0, 0.7, 3.0, 9.0}) EXPECT_NEAR(capProbability(0.3, r, kPi, 96, 96), 1.0, 1e-9) << r;
  EXPECT_NEAR(capProbability(0.2, 1e-9, kThetaF), (1 - std::cos(kThetaF)) / 2, 1e-9);
}

TEST(ProjectedNormalQuadrature, MatchesGoldenValues) {
  const auto g = golden();
  ASSERT_DOUBLE_EQ(g["friction_angle_deg"].get<double>(), 25.0);
  for (const auto& pt : g["points"]) {
    const double a = pt["angle_rad"], r = pt["ratio"], p = pt["p"];
    EXPECT_NEAR(capProbability(a, r, kThetaF), p, 2e-6) << "a=" << a << " r=" << r;
  }
}

TEST(FcLut, FullTableMatchesQuadratureAtEveryNode) {
  const FcLut& lut = defaultTable();
  ASSERT_EQ(lut.params().n_angle, 90);
  ASSERT_EQ(lut.params().n_ratio, 200);
  ASSERT_EQ(lut.params().trials, 100000u);
  double worst = 0;
  for (int i = 0; i < 90; ++i)
    for (int j = 0; j < 200; ++j) {
      const double want = capProbability(lut.angleAt(i), lut.ratioAt(j), kThetaF, 48, 48);
      const double diff = std::abs(lut.node(i, j) - want);
      worst = std::max(worst, diff);
      ASSERT_LT(diff, 0.01) << "node " << i << "," << j;
    }
  // 100000 trials: the binomial standard error is at most 0.0016.
  EXPECT_LT(worst, 0.008);
  EXPECT_GT(worst, 0.0);  // a sampled table is never exact
  RecordProperty("max_abs_diff_vs_quadrature", std::to_string(worst));
}

TEST(FcLut, LookUpMatchesGoldenValues) {
  const auto g = golden();
  const FcLut& lut = defaultTable();
  for (const auto& pt : g["points"]) {
    const double a = pt["angle_rad"], r = pt["ratio"], p = pt["p"];
    EXPECT_NEAR(lut.probability(a, r), p, 0.01) << "a=" << a << " r=" << r;
  }
}

TEST(FcLut, NodesAreTheBuildersPerNodeMonteCarlo) {
  const FcLut& lut = defaultTable();
  for (auto [i, j] : {std::pair{0, 0}, std::pair{17, 99}, std::pair{49, 150}, std::pair{89, 199}}) {
    const double p = nodeProbabilityMonteCarlo(lut.angleAt(i), lut.ratioAt(j), kThetaF, 100000, 1);
    EXPECT_FLOAT_EQ(lut.node(i, j), static_cast<float>(p)) << i << "," << j;
  }
}

TEST(FcLut, Limits) {
  // ratio -> infinity: 1 inside the cone, 0 outside.
  EXPECT_EQ(nodeProbabilityMonteCarlo(0.30, 1e4, kThetaF, 20000, 3), 1.0);
  EXPECT_EQ(nodeProbabilityMonteCarlo(0.50, 1e4, kThetaF, 20000, 3), 0.0);
  EXPECT_EQ(nodeProbabilityMonteCarlo(0.0, 1e4, 40.0 * kPi / 180, 20000, 3), 1.0);
  // ratio -> 0: the uniform-sphere cap fraction, within 4 binomial standard errors.
  const double cap = (1 - std::cos(kThetaF)) / 2;
  const int n = 200000;
  const double p0 = nodeProbabilityMonteCarlo(0.6, 1e-6, kThetaF, n, 5);
  EXPECT_NEAR(p0, cap, 4 * std::sqrt(cap * (1 - cap) / n));
  // The table's large-ratio column and the quadrature agree with the limits.
  const FcLut& lut = defaultTable();
  EXPECT_GT(lut.node(0, 199), 0.999);
  EXPECT_LT(lut.node(89, 199), 0.002);
  EXPECT_NEAR(capProbability(0.25, 60.0, kThetaF, 128, 128), 1.0, 1e-6);
  EXPECT_NEAR(capProbability(0.65, 60.0, kThetaF, 128, 128), 0.0, 1e-6);
  EXPECT_NEAR(lut.zeroRatioLimit(), cap, 1e-7);
}

TEST(FcLut, MonotoneInAngleAndInRatioInsideTheCone) {
  // The exact function (quadrature): decreasing in the angle for every ratio; increasing
  // in the ratio inside the cone; outside it rises and then falls (unimodal), so it is
  // decreasing in the ratio only beyond its peak.
  for (double r : {0.3, 1.0, 3.0, 7.0, 10.0}) {
    double prev = 2;
    for (double a = 0; a <= kPi / 4 + 1e-12; a += kPi / 40) {
      const double p = capProbability(a, r, kThetaF);
      EXPECT_LT(p, prev) << "a=" << a << " r=" << r;
      prev = p;
    }
  }
  for (double a : {0.0, 0.2, 0.4, kThetaF - 1e-3}) {
    double prev = -1;
    for (double r = 0.25; r <= 10; r += 0.25) {
      const double p = capProbability(a, r, kThetaF);
      EXPECT_GT(p, prev) << "a=" << a << " r=" << r;
      prev = p;
    }
  }
  for (double a : {0.5, 0.6, 0.785}) {
    std::vector<double> ps;
    for (double r = 0.25; r <= 10; r += 0.25) ps.push_back(capProbability(a, r, kThetaF));
    const size_t peak = std::max_element(ps.begin(), ps.end()) - ps.begin();
    for (size_t i = 0; i + 1 < ps.size(); ++i) {
      if (i < peak) {
        EXPECT_LT(ps[i], ps[i + 1]) << "a=" << a;
      } else {
        EXPECT_GT(ps[i], ps[i + 1]) << "a=" << a;
      }
    }
  }
  // The sampled table follows the same shape up to its sampling noise (common random
  // numbers make neighbouring nodes share most of it).
  const FcLut& lut = defaultTable();
  const float tol = 2e-3f;
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i + 1 < 90; ++i) ASSERT_LE(lut.node(i + 1, j), lut.node(i, j) + tol) << i << "," << j;
  for (int i = 0; lut.angleAt(i) < kThetaF; ++i)
    for (int j = 0; j + 1 < 200; ++j) ASSERT_GE(lut.node(i, j + 1), lut.node(i, j) - tol) << i << "," << j;
  for (int i = 0; i < 90; ++i) {
    if (lut.angleAt(i) < kThetaF + 0.1) continue;
    for (int j = 120; j + 1 < 200; ++j) ASSERT_LE(lut.node(i, j + 1), lut.node(i, j) + tol) << i << "," << j;
  }
}

TEST(FcLut, LookUpIsBilinearAndZeroOutside) {
  const FcLut& lut = defaultTable();
  for (int i = 0; i < 90; i += 7)
    for (int j = 0; j < 200; j += 13)
      EXPECT_NEAR(lut.probability(lut.angleAt(i), lut.ratioAt(j)), lut.node(i, j), 1e-6);
  EXPECT_NEAR(lut.probability(lut.angleAt(89), lut.ratioAt(199)), lut.node(89, 199), 1e-6);
  // Midpoint of a cell: the mean of its four corners.
  const double a = (lut.angleAt(10) + lut.angleAt(11)) / 2, r = (lut.ratioAt(40) + lut.ratioAt(41)) / 2;
  EXPECT_NEAR(lut.probability(a, r), (lut.node(10, 40) + lut.node(11, 40) + lut.node(10, 41) + lut.node(11, 41)) / 4,
              1e-6);
  // Along one axis: linear.
  const double r3 = lut.ratioAt(40) + 0.25 * (lut.ratioAt(41) - lut.ratioAt(40));
  EXPECT_NEAR(lut.probability(lut.angleAt(10), r3), 0.75 * lut.node(10, 40) + 0.25 * lut.node(10, 41), 1e-6);
  // Below the first ratio node: towards the uniform limit at ratio 0.
  EXPECT_NEAR(lut.probability(lut.angleAt(5), lut.ratioAt(0) / 2), (lut.zeroRatioLimit() + lut.node(5, 0)) / 2, 1e-6);
  // Outside the grid: 0 (note 16).
  EXPECT_EQ(lut.probability(kPi / 4 + 1e-9, 3.0), 0.0f);
  EXPECT_EQ(lut.probability(1.0, 3.0), 0.0f);
  // Above the grid: the ratio clamps to 10 (note 16, one rule for every caller).
  EXPECT_EQ(lut.probability(0.1, 10.0 + 1e-9), lut.probability(0.1, 10.0));
  EXPECT_EQ(lut.probability(0.1, 20.0), lut.probability(0.1, 10.0));
  EXPECT_EQ(lut.probability(0.1, HUGE_VAL), lut.probability(0.1, 10.0));
  EXPECT_GT(lut.probability(0.1, 20.0), 0.5f);
  EXPECT_EQ(lut.probability(kPi / 4 + 1e-6, 20.0), 0.0f);
  EXPECT_EQ(lut.clampRatio(25.0), 10.0);
  EXPECT_EQ(lut.clampRatio(3.0), 3.0);
  EXPECT_EQ(lut.probability(0.1, 0.0), 0.0f);
  EXPECT_EQ(lut.probability(0.1, -1.0), 0.0f);
  EXPECT_EQ(lut.probability(-0.1, 3.0), 0.0f);
  EXPECT_EQ(lut.probability(std::nan(""), 3.0), 0.0f);
  EXPECT_EQ(lut.probability(0.1, std::nan("")), 0.0f);
  EXPECT_GT(lut.probability(kPi / 4, 10.0), 0.0f);
}

TEST(FcLut, OtherFrictionAngle) {
  FcLutParams p;
  p.friction_angle_deg = 40;
  p.n_angle = 10;
  p.n_ratio = 20;
  p.trials = 20000;
  const FcLut lut = FcLut::build(p);
  EXPECT_NEAR(lut.zeroRatioLimit(), (1 - std::cos(40 * kPi / 180)) / 2, 1e-7);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 20; ++j) {
      const double want = capProbability(lut.angleAt(i), lut.ratioAt(j), 40 * kPi / 180, 48, 48);
      EXPECT_NEAR(lut.node(i, j), want, 4 * std::sqrt(0.25 / 20000) + 1e-3) << i << "," << j;
    }
  // A wider cone holds more probability than the 25 deg one.
  EXPECT_GT(lut.probability(0.4, 5.0), defaultTable().probability(0.4, 5.0) + 0.2);
}

TEST(FcLut, BuildIsDeterministicAndSeeded) {
  FcLutParams p;
  p.n_angle = 6;
  p.n_ratio = 8;
  p.trials = 5000;
  const FcLut a = FcLut::build(p), b = FcLut::build(p);
  EXPECT_EQ(a.values(), b.values());
  p.seed = 2;
  EXPECT_NE(a.values(), FcLut::build(p).values());
}

TEST(FcLut, FileRoundTripAndCorruptFiles) {
  const FcLut& lut = defaultTable();
  const fs::path file = tmpDir() / "fc_lut_roundtrip.bin";
  lut.save(file);
  const FcLut back = FcLut::load(file);
  EXPECT_EQ(back.values(), lut.values());
  EXPECT_EQ(back.header(), lut.header());
  EXPECT_EQ(back.header()["trials"], 100000);
  EXPECT_EQ(back.header()["friction_angle_deg"], 25.0);
  EXPECT_EQ(back.header()["seed"], 1);
  EXPECT_EQ(back.probability(0.3, 4.2), lut.probability(0.3, 4.2));

  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto expectError = [&](const std::string& content, const std::string& needle) {
    const fs::path bad = tmpDir() / "fc_lut_bad.bin";
    {
      std::ofstream out(bad, std::ios::binary);
      out << content;
    }
    try {
      FcLut::load(bad);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const DataError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(bad.string()), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  std::string flipped = bytes;
  flipped[bytes.size() - 1000] ^= 0x40;
  expectError(flipped, "checksum");
  expectError(bytes.substr(0, bytes.size() - 4), "truncated");
  expectError(bytes + "xx", "trailing");
  expectError(bytes.substr(0, 10), "magic");
  std::string magic = bytes;
  magic[0] = 'X';
  expectError(magic, "magic");
  std::string version = bytes;
  version[8] = 9;
  expectError(version, "version");
  std::string header = bytes;
  header[16] = '#';
  expectError(header, "header");
  EXPECT_THROW(FcLut::load(tmpDir() / "does_not_exist.bin"), DataError);
}

TEST(FcLut, InvalidParametersAreUsageErrors) {
  FcLutParams p;
  p.friction_angle_deg = 95;
  EXPECT_THROW(p.validate(), UsageError);
  p = FcLutParams{};
  p.n_ratio = 1;
  EXPECT_THROW(FcLut::build(p), UsageError);
  p = FcLutParams{};
  p.trials = 0;
  EXPECT_THROW(p.validate(), UsageError);
}

TEST(PForceClosure, ProductOfBothSidesAlongTheContactLine) {
  const FcLut& lut = defaultTable();
  const Eigen::Vector3d p1(0.1, 0.2, 0.3), p2(0.16, 0.2, 0.3);  // contact line along +x
  const double s = 0.02;
  const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() * s * s;
  // Outward gradients: -x at p1, +x at p2; |g| / sigma = 4.
  const Eigen::Vector3d g1(-4 * s, 0, 0), g2(4 * s, 0, 0);
  const double both = pForceClosure(lut, p1, g1, S, p2, g2, S);
  EXPECT_NEAR(both, std::pow(lut.probability(0.0, 4.0), 2), 1e-6);
  EXPECT_NEAR(both, std::pow(capProbability(0.0, 4.0, kThetaF), 2), 0.015);
  // Swapping the contacts changes nothing; inward (flipped) gradients are outside the grid.
  EXPECT_NEAR(pForceClosure(lut, p2, g2, S, p1, g1, S), both, 1e-12);
  EXPECT_EQ(pForceClosure(lut, p1, -g1, S, p2, g2, S), 0.0);
  EXPECT_EQ(pForceClosure(lut, p1, g1, S, p2, -g2, S), 0.0);
  // A gradient tilted by 0.2 rad about z, and eq 103: sigma_m = the largest std dev.
  const Eigen::Vector3d g1t = 4 * s * Eigen::Vector3d(-std::cos(0.2), std::sin(0.2), 0);
  Eigen::Matrix3d D = Eigen::Vector3d(s * s, 0.25 * s * s, 0.5 * s * s).asDiagonal();
  EXPECT_NEAR(pForceClosure(lut, p1, g1t, D, p2, g2, S), lut.probability(0.2, 4.0) * lut.probability(0.0, 4.0), 1e-6);
  // A full covariance: its largest eigenvalue (here a rotated copy of D).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(pForceClosure(lut, p1, g1t, R * D * R.transpose(), p2, g2, S),
              lut.probability(0.2, 4.0) * lut.probability(0.0, 4.0), 1e-5);
  // Scale invariance: g -> c g, Sigma -> c^2 Sigma.
  EXPECT_NEAR(pForceClosure(lut, p1, 3 * g1t, 9 * D, p2, 3 * g2, 9 * S), pForceClosure(lut, p1, g1t, D, p2, g2, S),
              1e-6);
  // Degenerate inputs.
  EXPECT_EQ(pForceClosure(lut, p1, Eigen::Vector3d::Zero(), S, p2, g2, S), 0.0);
  EXPECT_EQ(pForceClosure(lut, p1, g1, S, p1, g2, S), 0.0);
  // Ratios above the grid (here 50) clamp to ratio 10 (note 16); a zero covariance is an
  // infinite ratio, clamped the same way.
  const Eigen::Matrix3d tight = S / 156.25;  // sigma = s / 12.5: ratio 4 -> 50
  EXPECT_NEAR(pForceClosure(lut, p1, g1, tight, p2, g2, tight), std::pow(lut.probability(0.0, 10.0), 2), 1e-6);
  EXPECT_NEAR(pForceClosure(lut, p1, g1, Eigen::Matrix3d::Zero(), p2, g2, S),
              lut.probability(0.0, 10.0) * lut.probability(0.0, 4.0), 1e-6);
  EXPECT_EQ(pForceClosure(lut, p1, g1, -S, p2, g2, S), 0.0);  // not a covariance
}

TEST(PForceClosure, AgreesWithQuadratureOnRandomContacts) {
  const FcLut& lut = defaultTable();
  Rng rng = makeRng(11);
  int inside = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d line =
        Eigen::Vector3d(standardNormal(rng), standardNormal(rng), standardNormal(rng)).normalized();
    Eigen::Vector3d g(standardNormal(rng), standardNormal(rng), standardNormal(rng));
    g = (line + 0.5 * g).normalized() * uniform(rng, 0.1, 2.0);
    const double sd = uniform(rng, 0.05, 1.0);
    const Eigen::Matrix3d S = Eigen::Vector3d(sd * sd, 0.3 * sd * sd, 0.6 * sd * sd).asDiagonal();
    const double angle = std::acos(std::clamp(g.normalized().dot(line), -1.0, 1.0));
    const double ratio = g.norm() / sd;
    const double got = contactProbability(lut, g, S, line);
    if (angle > kPi / 4) {
      EXPECT_EQ(got, 0.0);
      continue;
    }
    ++inside;
    // Above the grid the ratio clamps to 10 (note 16): the quadrature at ratio 10.
    EXPECT_NEAR(got, capProbability(angle, std::min(ratio, 10.0), kThetaF, 48, 48), 0.01) << angle << " " << ratio;
  }
  EXPECT_GT(inside, 50);
}
