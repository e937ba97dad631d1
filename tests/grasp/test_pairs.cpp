// Contact pairs (thesis eq 97-107, eq 11): the accelerated search against the brute force,
// and the force-closure behaviour on analytic boxes.
#include <cmath>

#include <gtest/gtest.h>

#include "grasp_test_volumes.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/grasp/contacts.hpp"
#include "probgrasp/grasp/pairs.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
namespace tv = probgrasp::grasp::testvol;

namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d randomUnit(Rng& rng) {
  Eigen::Vector3d v(standardNormal(rng), standardNormal(rng), standardNormal(rng));
  return v.normalized();
}

/// Half the contacts on a 3.5 cm sphere with noisy radial normals (many antipodal pairs),
/// half anywhere with any normal (within 6 cm, or 3 m for every sixth seed); some
/// duplicates; variances from W in [5, 2000].
std::vector<Contact> randomCloud(std::uint64_t seed, size_t n) {
  Rng rng = makeRng(seed, 7);
  std::vector<Contact> c;
  for (size_t i = 0; i < n; ++i) {
    Contact k;
    k.voxel.setZero();
    if (i % 2 == 0) {
      const Eigen::Vector3d u = randomUnit(rng);
      k.position = 0.035 * u;
      k.normal = (u + 0.15 * randomUnit(rng)).normalized();
    } else {
      // Every sixth seed spreads these over 6 m: the grid then enlarges its cells.
      const double e = seed % 6 == 0 ? 3.0 : 0.06;
      k.position = Eigen::Vector3d(uniform(rng, -e, e), uniform(rng, -e, e), uniform(rng, -e, e));
      k.normal = randomUnit(rng);
    }
    if (i % 37 == 5 && !c.empty()) k.position = c.back().position;  // coincident contacts
    k.gradient = uniform(rng, 0.2, 0.8) * k.normal;
    for (int a = 0; a < 3; ++a) k.gradient_var[a] = 2.0 / uniform(rng, 5, 2000);
    k.sigma_p = 0.1;
    c.push_back(k);
  }
  return c;
}

void expectSamePairs(const std::vector<ContactPair>& want, const std::vector<ContactPair>& got) {
  ASSERT_EQ(want.size(), got.size());
  for (size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(want[i].a, got[i].a) << i;
    ASSERT_EQ(want[i].b, got[i].b) << i;
    EXPECT_EQ(want[i].p_fc, got[i].p_fc) << i;
    EXPECT_EQ(want[i].p_a, got[i].p_a) << i;
    EXPECT_EQ(want[i].p_b, got[i].p_b) << i;
    EXPECT_EQ(want[i].width_m, got[i].width_m) << i;
  }
}

/// Box contacts: centre, half sizes [m], weight W on a 0.16 m grid of 4 mm voxels.
ContactSet boxContacts(const Eigen::Vector3d& hs, float W) {
  fusion::TsdfVolume vol =
      tv::makeVolume(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.16)), 0.004, 0.012);
  tv::fill(vol, tv::boxSdf(Eigen::Vector3d(0.0801, 0.0797, 0.0803), hs), tv::constantWeight(W));
  return extractContacts(vol, tv::handParams(vol), vol.box(), ContactParams{});
}

double faceAngle(const Eigen::Vector3d& n, int axis) { return std::acos(std::min(1.0, std::abs(n[axis]))); }
}  // namespace

TEST(Pairs, AcceleratedEqualsBruteForceOnRandomClouds) {
  const stats::FcLut& lut = tv::testLut();
  size_t total = 0;
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    const std::vector<Contact> c = randomCloud(seed, 300 + 20 * seed);
    PairParams p;
    p.p_threshold = std::vector<double>{0.85, 0.5, 0.2, 0.0}[seed % 4];
    p.min_width_m = seed % 3 == 0 ? 0.01 : 0.0;
    PairStats sb, sa;
    const auto want = findPairsBruteForce(c, lut, p, &sb);
    const auto got = findPairs(c, lut, p, &sa);
    expectSamePairs(want, got);
    EXPECT_EQ(sb.kept, want.size());
    EXPECT_EQ(sa.kept, got.size());
    EXPECT_LE(sa.candidates_visited, sb.candidates_visited);
    for (const auto& q : want) {
      EXPECT_LT(q.a, q.b);
      EXPECT_GT(double(q.p_fc), p.p_threshold);
      // The brute force is lib/stats' pair probability.
      const Eigen::Matrix3d Sa = c[q.a].gradient_var.asDiagonal(), Sb = c[q.b].gradient_var.asDiagonal();
      EXPECT_FLOAT_EQ(q.p_fc, float(stats::pForceClosure(lut, c[q.a].position, c[q.a].gradient, Sa, c[q.b].position,
                                                         c[q.b].gradient, Sb)));
    }
    total += want.size();
  }
  EXPECT_GT(total, 2000u);  // the comparison covers many pairs
}

TEST(Pairs, AcceleratedEqualsBruteForceOnSphereAndBoxContacts) {
  const stats::FcLut& lut = tv::testLut();
  fusion::TsdfVolume vol =
      tv::makeVolume(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.12)), 0.003, 0.009);
  tv::fill(vol, tv::sphereSdf(Eigen::Vector3d(0.0601, 0.0598, 0.0603), 0.035),
           [](const Eigen::Vector3i& v, const Eigen::Vector3d&) {
             return float(40 + (v.x() * 7 + v.y() * 3 + v.z()) % 200);
           });
  const ContactSet sphere = extractContacts(vol, tv::handParams(vol), vol.box(), ContactParams{});
  const ContactSet box = boxContacts(Eigen::Vector3d(0.0201, 0.0303, 0.0252), 300.f);
  for (const ContactSet* s : {&sphere, &box})
    for (double thr : {0.85, 0.3}) {
      ASSERT_GT(s->contacts.size(), 500u);
      PairParams p;
      p.p_threshold = thr;
      const auto want = findPairsBruteForce(s->contacts, lut, p);
      EXPECT_GT(want.size(), 100u);
      expectSamePairs(want, findPairs(s->contacts, lut, p));
    }
}

TEST(Pairs, DeterministicForAnyThreadCount) {
  const stats::FcLut& lut = tv::testLut();
  const std::vector<Contact> c = randomCloud(99, 3000);
  PairParams p;
  p.p_threshold = 0.3;
  const int before = threadCount();
  setThreadCount(1);
  const auto a = findPairs(c, lut, p);
  setThreadCount(2);
  const auto b = findPairs(c, lut, p);
  setThreadCount(before);
  expectSamePairs(a, b);
}

TEST(Pairs, NarrowBoxGivesParallelFacePairsOnly) {
  // 4 cm across x (inside the 8 cm opening), 12 cm across y (wider), 6 cm tall.
  const ContactSet s = boxContacts(Eigen::Vector3d(0.0201, 0.0603, 0.0302), 400.f);
  const auto pairs = findPairs(s.contacts, tv::testLut(), PairParams{});
  ASSERT_GT(pairs.size(), 50u);
  float best = 0;
  for (const ContactPair& q : pairs) {
    const Contact& a = s.contacts[q.a];
    const Contact& b = s.contacts[q.b];
    const Eigen::Vector3d u = (a.position - b.position).normalized();
    EXPECT_GT(std::abs(u.x()), std::cos(15 * kPi / 180));  // across the narrow side only
    EXPECT_LT(faceAngle(a.normal, 0), 10 * kPi / 180);     // face normals, no edge contacts
    EXPECT_LT(faceAngle(b.normal, 0), 10 * kPi / 180);
    EXPECT_NEAR(q.width_m, 0.0402, 0.004);
    best = std::max(best, q.p_fc);
  }
  EXPECT_GT(best, 0.95f);
}

TEST(Pairs, WideBoxGivesNoPairsAcrossTheWideSide) {
  // 10 cm across x and 12 cm across y: both wider than the opening.
  const ContactSet s = boxContacts(Eigen::Vector3d(0.0502, 0.0603, 0.0302), 400.f);
  ASSERT_GT(s.contacts.size(), 500u);
  EXPECT_TRUE(findPairs(s.contacts, tv::testLut(), PairParams{}).empty());
  // Even the least likely pairs (corner pairs at 45 deg) never span a wide side.
  PairParams p;
  p.p_threshold = 0.0;
  for (const ContactPair& q : findPairs(s.contacts, tv::testLut(), p)) {
    const Eigen::Vector3d u = (s.contacts[q.a].position - s.contacts[q.b].position).normalized();
    EXPECT_LT(std::abs(u.x()), 0.9);
    EXPECT_LT(std::abs(u.y()), 0.9);
    EXPECT_LT(q.p_fc, 0.1f);
  }
}

TEST(Pairs, ForceClosureFallsAsGradientVarianceRises) {
  const Eigen::Vector3d hs(0.0201, 0.0303, 0.0302);
  double prev_best = 2, prev_mean = 2;
  size_t prev_count = 0;
  bool first = true;
  for (float W : {400.f, 100.f, 40.f, 20.f}) {
    const ContactSet s = boxContacts(hs, W);
    PairParams p;
    p.p_threshold = 0.0;
    const auto pairs = findPairs(s.contacts, tv::testLut(), p);
    double best = 0, sum = 0;
    size_t n = 0, above = 0;
    for (const ContactPair& q : pairs) {
      const Contact& a = s.contacts[q.a];
      const Contact& b = s.contacts[q.b];
      if (faceAngle(a.normal, 0) > 1e-3 || faceAngle(b.normal, 0) > 1e-3) continue;
      const Eigen::Vector3d u = (a.position - b.position).normalized();
      if (std::abs(u.x()) < std::cos(1e-3)) continue;  // the same straight face pairs each time
      best = std::max(best, double(q.p_fc));
      sum += q.p_fc;
      ++n;
      above += q.p_fc > 0.85f;
    }
    ASSERT_GT(n, 20u) << W;
    const double mean = sum / n;
    if (!first) {
      EXPECT_LT(best, prev_best) << W;
      EXPECT_LT(mean, prev_mean) << W;
      EXPECT_LE(above, prev_count) << W;
    }
    first = false;
    prev_best = best;
    prev_mean = mean;
    prev_count = above;
  }
  EXPECT_EQ(prev_count, 0u);  // at W = 20 nothing passes P_thr = 0.85
}

TEST(Pairs, RatioAboveGridClamps) {
  // W = 5000: ||g|| / sigma_m ~ 33, above the table's 10: read at ratio 10 (FcLut::clampRatio),
  // the same value fc-lut --query gives, so the faces' pairs pass.
  const ContactSet s = boxContacts(Eigen::Vector3d(0.0201, 0.0303, 0.0302), 5000.f);
  const std::vector<ContactPair> pairs = findPairs(s.contacts, tv::testLut(), PairParams{});
  ASSERT_FALSE(pairs.empty());
  // Every side reads the table's last ratio column: no pair can exceed its largest node.
  const stats::FcLut& lut = tv::testLut();
  float col_max = 0.f;
  for (int i = 0; i < lut.params().n_angle; ++i) col_max = std::max(col_max, lut.node(i, lut.params().n_ratio - 1));
  for (const ContactPair& q : pairs) EXPECT_LE(q.p_fc, col_max * col_max * (1 + 1e-6f));
}

TEST(Pairs, AntipodalPairsMatchEq11BruteForce) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const std::vector<Contact> c = randomCloud(seed + 100, 500);
    PairParams p;
    p.min_width_m = seed % 2 ? 0.0 : 0.02;
    p.friction_angle_rad = (10.0 + 2 * seed) * kPi / 180;
    std::vector<std::pair<uint32_t, uint32_t>> want;
    const double cf = std::cos(p.friction_angle_rad);
    for (size_t a = 0; a < c.size(); ++a)
      for (size_t b = a + 1; b < c.size(); ++b) {
        const Eigen::Vector3d d = c[a].position - c[b].position;
        const double w = d.norm();
        if (!(w > 0) || w < p.min_width_m || w > p.max_width_m) continue;
        if (c[a].normal.dot(d) / w > cf && c[b].normal.dot(-d) / w > cf) want.emplace_back(a, b);
      }
    const auto got = findAntipodalPairs(c, p);
    ASSERT_EQ(got.size(), want.size()) << seed;
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].a, want[i].first);
      EXPECT_EQ(got[i].b, want[i].second);
      EXPECT_EQ(got[i].p_fc, 1.f);
    }
    EXPECT_GT(want.size(), 10u);
  }
}

TEST(Pairs, BadParametersAreUsageErrors) {
  PairParams p;
  p.max_width_m = 0;
  EXPECT_THROW(findPairs({}, tv::testLut(), p), UsageError);
  p = PairParams{};
  p.p_threshold = 1.5;
  EXPECT_THROW(findPairsBruteForce({}, tv::testLut(), p), UsageError);
  p = PairParams{};
  p.min_width_m = 0.1;
  EXPECT_THROW(findAntipodalPairs({}, p), UsageError);
  EXPECT_TRUE(findPairs({}, tv::testLut(), PairParams{}).empty());
}

TEST(Pairs, BestProbabilityEqualsTheBruteForceMaximum) {
  // The bounded search's maximum is the brute force's, bit for bit, on random clouds
  // (scaled variances give maxima far below and near 1), with and without a lower bound,
  // and does not depend on p_threshold.
  const stats::FcLut& lut = tv::testLut();
  int below = 0, above = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    std::vector<Contact> c = randomCloud(seed, 200 + 15 * seed);
    const double scale = std::vector<double>{1.0, 20.0, 200.0, 0.05}[seed % 4];
    for (Contact& k : c) k.gradient_var *= scale;
    PairParams p;
    p.p_threshold = seed % 2 ? 0.85 : 0.3;
    p.min_width_m = seed % 3 == 0 ? 0.01 : 0.0;
    float want = 0.f;
    PairParams all = p;
    all.p_threshold = 0.0;
    for (const ContactPair& q : findPairsBruteForce(c, lut, all)) want = std::max(want, q.p_fc);
    EXPECT_EQ(bestPairProbabilityBruteForce(c, lut, p), want) << seed;
    EXPECT_EQ(bestPairProbability(c, lut, p), want) << seed;
    EXPECT_EQ(bestPairProbability(c, lut, p, 0.5f * want), want) << seed;
    EXPECT_EQ(bestPairProbability(c, lut, p, 1.0f), 1.0f);  // the lower bound is kept
    (double(want) > 0.85 ? above : below) += 1;
  }
  EXPECT_GT(below, 3);
  EXPECT_GT(above, 3);
  EXPECT_EQ(bestPairProbability({}, lut, PairParams{}), 0.f);
}

TEST(Pairs, BestProbabilityOnBoxContacts) {
  // A box narrower than the opening: the maximum is that of its passing pairs; with a
  // noisier surface (lower W) nothing passes and the maximum is still the brute force's.
  const stats::FcLut& lut = tv::testLut();
  for (float W : {300.f, 12.f}) {
    const ContactSet box = boxContacts(Eigen::Vector3d(0.0201, 0.0303, 0.0252), W);
    PairParams p;
    const float want = bestPairProbabilityBruteForce(box.contacts, lut, p);
    EXPECT_EQ(bestPairProbability(box.contacts, lut, p), want) << W;
    const auto passing = findPairs(box.contacts, lut, p);
    if (!passing.empty()) {
      float m = 0.f;
      for (const auto& q : passing) m = std::max(m, q.p_fc);
      EXPECT_EQ(m, want);
    } else {
      EXPECT_GT(want, 0.f) << W;
      EXPECT_LE(double(want), p.p_threshold);
    }
  }
}
