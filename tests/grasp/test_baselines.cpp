// Baseline scores: grasp energy (eq 13-14), pair score (eq 19), cluster quality (eq 20).
#include <cmath>

#include <gtest/gtest.h>

#include "probgrasp/grasp/baselines.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;

namespace {
constexpr double kPi = 3.14159265358979323846;

Contact contact(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  Contact c;
  c.voxel.setZero();
  c.position = p;
  c.normal = n.normalized();
  c.gradient = c.normal;
  c.gradient_var = Eigen::Vector3d::Constant(0.01);
  return c;
}

Eigen::Vector3d inXY(double deg) { return {std::cos(deg * kPi / 180), std::sin(deg * kPi / 180), 0}; }
}  // namespace

TEST(Baselines, EnergyScoreIsInverseSpringEnergy) {
  const Contact l = contact({0, 0, 0}, {-1, 0, 0}), r = contact({0.03, 0.04, 0}, {1, 0, 0});
  EnergyParams p;
  p.kappa_n_per_m = 2.0;
  // E_g = kappa * 0.05 / 2 = 0.05, G_s = 20.
  EXPECT_NEAR(energyScore(l, r, p), 20.0, 1e-12);
  p.kappa_n_per_m = 1.0;
  EXPECT_NEAR(energyScore(l, r, p), 40.0, 1e-12);
}

TEST(Baselines, PairScoreEq19HandComputation) {
  // c_l at the origin, c_r 4 cm along +x; u_lr = -x, u_rl = +x.
  const Contact l = contact({0, 0, 0}, -inXY(10)), r = contact({0.04, 0, 0}, inXY(-20));
  EXPECT_NEAR(pairScore(l, r), 0.5 * (std::cos(10 * kPi / 180) + std::cos(20 * kPi / 180)), 1e-12);
  EXPECT_NEAR(pairScore(r, l), pairScore(l, r), 1e-15);  // symmetric
  // Perfectly antipodal: 1; both normals pointing the same way: 0; inward: -1.
  EXPECT_NEAR(pairScore(contact({0, 0, 0}, {-1, 0, 0}), contact({0.04, 0, 0}, {1, 0, 0})), 1.0, 1e-15);
  EXPECT_NEAR(pairScore(contact({0, 0, 0}, {1, 0, 0}), contact({0.04, 0, 0}, {1, 0, 0})), 0.0, 1e-15);
  EXPECT_NEAR(pairScore(contact({0, 0, 0}, {1, 0, 0}), contact({0.04, 0, 0}, {-1, 0, 0})), -1.0, 1e-15);
}

TEST(Baselines, ClusterQualityEq20HandBuiltSet) {
  // Grasp frame: z = approach, y = closing axis; pads at y = +-0.02.
  std::vector<Contact> c = {
      contact({0.000, -0.020, 0.000}, {0, -1, 0}),  // 0 left pad
      contact({0.000, 0.020, 0.000}, inXY(80)),     // 1 right pad, 10 deg off
      contact({0.005, -0.021, 0.004}, {0, -1, 0}),  // 2 left pad, offset in x and z
      contact({0.005, 0.019, -0.004}, {0, 1, 0}),   // 3 right pad
      contact({0.000, -0.020, 0.020}, {0, -1, 0}),  // 4 too deep (|z| > 0.00925)
      contact({0.000, 0.020, 0.020}, {0, 1, 0}),    // 5 too deep
      contact({0.012, -0.020, 0.000}, {0, -1, 0}),  // 6 beyond the pad width (|x| > 0.00875)
      contact({0.000, 0.010, 0.000}, {0, -1, 0}),   // 7 right side, but paired with 1 (same side)
  };
  auto pr = [](uint32_t a, uint32_t b) {
    ContactPair q;
    q.a = a;
    q.b = b;
    q.p_fc = 1;
    return q;
  };
  const std::vector<ContactPair> pairs = {pr(0, 1), pr(2, 3), pr(0, 3), pr(4, 5), pr(6, 1), pr(1, 7), pr(2, 5)};
  ClusterParams p;
  size_t members = 0;
  const double q = clusterQuality(c, pairs, Eigen::Isometry3d::Identity(), p, &members);
  EXPECT_EQ(members, 3u);  // (0,1), (2,3), (0,3)
  const double s01 = pairScore(c[0], c[1]), s23 = pairScore(c[2], c[3]), s03 = pairScore(c[0], c[3]);
  // s01 by hand: n_0 . u = 1, n_1 . (0, 1, 0) = cos 10 deg.
  EXPECT_NEAR(s01, 0.5 * (1 + std::cos(10 * kPi / 180)), 1e-12);
  const double want = (1 - std::exp(-0.5 * 3)) * (s01 + s23 + s03) / 3;
  EXPECT_NEAR(q, want, 1e-12);

  // The same scene moved rigidly (contacts and grasp frame) gives the same quality.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.3, -0.1, 0.5);
  std::vector<Contact> moved = c;
  for (Contact& k : moved) {
    k.position = T * k.position;
    k.normal = T.linear() * k.normal;
  }
  size_t m2 = 0;
  EXPECT_NEAR(clusterQuality(moved, pairs, T, p, &m2), want, 1e-12);
  EXPECT_EQ(m2, 3u);

  // sigma controls the saturation: larger clusters count more.
  p.sigma = 2.0;
  EXPECT_NEAR(clusterQuality(c, pairs, Eigen::Isometry3d::Identity(), p),
              (1 - std::exp(-6.0)) * want / (1 - std::exp(-1.5)), 1e-12);
  // No member: 0.
  EXPECT_EQ(clusterQuality(c, {pr(4, 5)}, Eigen::Isometry3d::Identity(), p, &members), 0.0);
  EXPECT_EQ(members, 0u);
}
