// Contacts (thesis eq 91-96, note 15) on volumes filled by hand with analytic distances.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "grasp_test_volumes.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/grasp/contacts.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
namespace tv = probgrasp::grasp::testvol;

namespace {
constexpr double kVs = 0.002, kXi = 0.006;
constexpr double kPi = 3.14159265358979323846;
const Eigen::AlignedBox3d kGrid(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.064));
// Inner box: keeps the grid's border voxels (one-sided everywhere) out of the counts.
const Eigen::AlignedBox3d kInner(Eigen::Vector3d::Constant(0.01), Eigen::Vector3d::Constant(0.054));

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

const Contact* findContact(const ContactSet& s, const Eigen::Vector3i& voxel, int axis) {
  for (const Contact& c : s.contacts)
    if (c.voxel == voxel && c.axis == axis) return &c;
  return nullptr;
}

ContactParams noFilters() {
  ContactParams p;
  p.semi_horizontal = false;
  p.neighbour_consistency = false;
  return p;
}
}  // namespace

TEST(Contacts, PlaneGradientDirectionScaleAndVariance) {
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 0.3, 0.2).normalized();
  const Eigen::Vector3d c(0.0321, 0.0317, 0.0323);
  tv::fill(vol, tv::planeSdf(c, n), tv::constantWeight(10.f));
  const ContactSet s = extractContacts(vol, tv::handParams(vol), kInner, ContactParams{});
  ASSERT_GT(s.contacts.size(), 200u);
  EXPECT_EQ(s.stats.kept, s.contacts.size());
  EXPECT_EQ(s.stats.rejected_up + s.stats.rejected_neighbours + s.stats.rejected_gradient + s.stats.kept,
            s.stats.crossings);
  EXPECT_EQ(s.stats.rejected_up, 0u);
  for (const Contact& k : s.contacts) {
    // A linear field: interpolation is exact, central differences are 2 vs / xi * n.
    EXPECT_LT(std::abs(n.dot(k.position - c)), 1e-7);
    EXPECT_LT(angleBetween(k.gradient, n), 1e-5);
    EXPECT_NEAR(k.gradient.norm(), 2 * kVs / kXi, 1e-5);
    EXPECT_LT((k.normal - n).norm(), 1e-5);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(k.gradient_var[a], 2.0 / 10.0, 1e-12);  // eq 92: 1/W + 1/W
    EXPECT_NEAR(k.sigma_p, std::sqrt(1.0 / 10.0), 1e-7);
    EXPECT_TRUE(kInner.contains(k.position));
  }
}

TEST(Contacts, Eq92And93HandComputation) {
  // mu along x for x = 2..5 (constant in y and z); W along x; a crossing between x = 3 and 4.
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  const float mu[4] = {-0.7f, -0.25f, 0.5f, 0.9f};
  const float W[4] = {10.f, 20.f, 40.f, 8.f};
  for (int z = 2; z <= 9; ++z)
    for (int y = 2; y <= 9; ++y)
      for (int x = 2; x <= 5; ++x) vol.setVoxel({x, y, z}, {mu[x - 2], W[x - 2]});
  const ContactSet s = extractContacts(vol, tv::handParams(vol), vol.box(), noFilters());
  EXPECT_EQ(s.stats.crossings, 64u);
  const Contact* k = findContact(s, {3, 5, 6}, 0);
  ASSERT_NE(k, nullptr);
  const double b1 = 0.5 / 0.75, b2 = 0.25 / 0.75;  // eq 54 weights: |mu2| / sum, |mu1| / sum
  const double g1x = 0.5 - (-0.7), g2x = 0.9 - (-0.25);
  EXPECT_NEAR(k->gradient.x(), b1 * g1x + b2 * g2x, 1e-6);
  EXPECT_NEAR(k->gradient.y(), 0.0, 1e-12);
  EXPECT_NEAR(k->gradient.z(), 0.0, 1e-12);
  const double v1x = 1.0 / 40 + 1.0 / 10, v2x = 1.0 / 8 + 1.0 / 20;
  EXPECT_NEAR(k->gradient_var.x(), b1 * v1x + b2 * v2x, 1e-9);
  const double v1y = 2.0 / 20, v2y = 2.0 / 40;
  EXPECT_NEAR(k->gradient_var.y(), b1 * v1y + b2 * v2y, 1e-9);
  EXPECT_NEAR(k->gradient_var.z(), b1 * v1y + b2 * v2y, 1e-9);
  const Eigen::Vector3d want = b1 * vol.voxelCenter({3, 5, 6}) + b2 * vol.voxelCenter({4, 5, 6});
  EXPECT_LT((k->position - want).norm(), 1e-12);
  EXPECT_NEAR(k->sigma_p, std::sqrt(1.0 / 20), 1e-9);
  EXPECT_GT(k->normal.x(), 0.999999);  // towards mu > 0, out of the object

  // At y = 2 the -y neighbour is unknown: twice the one-sided difference (0 here) and the
  // variance of that doubled difference, 4 (1/W_p + 1/W_0).
  const Contact* e = findContact(s, {3, 2, 6}, 0);
  ASSERT_NE(e, nullptr);
  EXPECT_NEAR(e->gradient_var.y(), b1 * 4 * (2.0 / 20) + b2 * 4 * (2.0 / 40), 1e-9);
  EXPECT_NEAR(e->gradient_var.x(), k->gradient_var.x(), 1e-12);
  EXPECT_NEAR(e->gradient_var.z(), k->gradient_var.z(), 1e-12);
}

TEST(Contacts, OneSidedGradientIsDoubledAndFreeCountsAsMissing) {
  // x-gradient at x = 4 with x = 5 free (NaN): 2 (mu(4) - mu(3)), variance 4 (1/W3 + 1/W4).
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  for (int z = 2; z <= 9; ++z)
    for (int y = 2; y <= 9; ++y) {
      vol.setVoxel({2, y, z}, {-0.6f, 10.f});
      vol.setVoxel({3, y, z}, {-0.2f, 20.f});
      vol.setVoxel({4, y, z}, {0.3f, 30.f});
      vol.setVoxel({5, y, z}, {std::nanf(""), 0.f});
    }
  const ContactSet s = extractContacts(vol, tv::handParams(vol), vol.box(), noFilters());
  const Contact* k = findContact(s, {3, 5, 5}, 0);
  ASSERT_NE(k, nullptr);
  const double b1 = 0.3 / 0.5, b2 = 0.2 / 0.5;
  EXPECT_NEAR(k->gradient.x(), b1 * (0.3 - (-0.6)) + b2 * 2 * (0.3 - (-0.2)), 1e-6);
  EXPECT_NEAR(k->gradient_var.x(), b1 * (1.0 / 30 + 1.0 / 10) + b2 * 4 * (1.0 / 20 + 1.0 / 30), 1e-7);  // float weights
  EXPECT_EQ(s.stats.crossings, 64u);  // no crossing towards the free voxels
}

TEST(Contacts, NoGradientWithoutNeighboursAndIsolatedCrossingRejected) {
  // A single row along x (y = 5 only): no y neighbours, so no usable gradient.
  {
    fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
    for (int z = 2; z <= 9; ++z) {
      vol.setVoxel({3, 5, z}, {-0.4f, 10.f});
      vol.setVoxel({4, 5, z}, {0.4f, 10.f});
    }
    const ContactSet s = extractContacts(vol, tv::handParams(vol), vol.box(), ContactParams{});
    EXPECT_EQ(s.stats.crossings, 8u);
    EXPECT_EQ(s.stats.rejected_gradient, 8u);
    EXPECT_TRUE(s.contacts.empty());
  }
  // One negative voxel A, B = A + x, and the N6 neighbours of both measured positive: the
  // crossing A-B has a gradient, its triangle partners do not (their diagonals are unknown).
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  const Eigen::Vector3i A(10, 10, 10), B(11, 10, 10);
  for (const Eigen::Vector3i& v : {A, B})
    for (int a = 0; a < 3; ++a)
      for (int sgn : {-1, 1}) vol.setVoxel(v + sgn * Eigen::Vector3i::Unit(a), {0.5f, 10.f});
  vol.setVoxel(A, {-0.5f, 10.f});
  vol.setVoxel(B, {0.5f, 10.f});
  ContactParams p;
  const ContactSet s = extractContacts(vol, tv::handParams(vol), vol.box(), p);
  EXPECT_EQ(s.stats.crossings, 6u);
  EXPECT_EQ(s.stats.rejected_gradient, 5u);
  EXPECT_EQ(s.stats.rejected_neighbours, 1u);
  EXPECT_TRUE(s.contacts.empty());
  p.neighbour_consistency = false;
  const ContactSet t = extractContacts(vol, tv::handParams(vol), vol.box(), p);
  ASSERT_EQ(t.contacts.size(), 1u);
  EXPECT_EQ(t.contacts[0].voxel, A);
  EXPECT_NEAR(t.contacts[0].gradient.x(), 0.5 * 0.0 + 0.5 * 1.0, 1e-6);
}

TEST(Contacts, ThresholdAndUnknownNeighbours) {
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 0.2, 0.1).normalized();
  // W = 3 on the half y < 0.032, 10 elsewhere; sigma_thr = 0.5 needs W > 4.
  tv::fill(vol, tv::planeSdf(Eigen::Vector3d::Constant(0.0321), n),
           [](const Eigen::Vector3i&, const Eigen::Vector3d& c) { return c.y() < 0.032 ? 3.f : 10.f; });
  const ContactSet s = extractContacts(vol, tv::handParams(vol), vol.box(), noFilters());
  for (const Contact& k : s.contacts) EXPECT_GT(k.position.y(), 0.032 - kVs);
  ContactParams all = noFilters();
  all.apply_threshold = false;
  const ContactSet t = extractContacts(vol, tv::handParams(vol), vol.box(), all);
  EXPECT_GT(t.contacts.size(), s.contacts.size() + 100);
  // The W >= W_thr rule of the other variants (inclusive, note 6): W = 3 passes W_thr = 3.
  fusion::FusionParams trad = tv::handParams(vol);
  trad.variant = fusion::Variant::Traditional;
  trad.weight_threshold = 3.0;
  EXPECT_EQ(extractContacts(vol, trad, vol.box(), noFilters()).contacts.size(), t.contacts.size());
  trad.weight_threshold = 3.001;
  EXPECT_EQ(extractContacts(vol, trad, vol.box(), noFilters()).contacts.size(), s.contacts.size());
}

TEST(Contacts, SameCrossingsAndOrderAsExtractSurfaceAndBoxFilter) {
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  tv::fill(vol, tv::sphereSdf(Eigen::Vector3d(0.0321, 0.0318, 0.0324), 0.02), tv::constantWeight(10.f));
  const fusion::FusionParams fp = tv::handParams(vol);
  const Eigen::AlignedBox3d half(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.064, 0.064, 0.03));
  fusion::ExtractionParams ep;
  ep.crop = half;
  const auto surf = fusion::extractSurface(vol, fp.variant, fp, ep);
  const ContactSet s = extractContacts(vol, fp, half, noFilters());
  EXPECT_EQ(s.stats.crossings, surf.size());
  ASSERT_EQ(s.contacts.size(), surf.size());
  for (size_t i = 0; i < surf.size(); ++i) {
    EXPECT_LT((s.contacts[i].position - surf[i].position.cast<double>()).norm(), 1e-6);
    EXPECT_TRUE(half.contains(s.contacts[i].position));
    EXPECT_LT((s.contacts[i].normal - surf[i].normal.cast<double>()).norm(), 1e-4);
  }
}

TEST(Contacts, SphereNormalsAndSemiHorizontalFilter) {
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  const Eigen::Vector3d c(0.0321, 0.0318, 0.0324);
  tv::fill(vol, tv::sphereSdf(c, 0.02), tv::constantWeight(10.f));
  const ContactSet all = extractContacts(vol, tv::handParams(vol), kGrid, noFilters());
  ASSERT_GT(all.contacts.size(), 1000u);
  double worst = 0;
  for (const Contact& k : all.contacts) worst = std::max(worst, angleBetween(k.gradient, k.position - c));
  EXPECT_LT(worst, 2.0 * kPi / 180);  // central differences on a 10-voxel radius
  ContactParams up;
  up.neighbour_consistency = false;
  const ContactSet s = extractContacts(vol, tv::handParams(vol), kGrid, up);
  size_t expected_up = 0;
  for (const Contact& k : all.contacts)
    if (!(angleBetween(Eigen::Vector3d::UnitZ(), k.gradient) > kPi / 6)) ++expected_up;
  EXPECT_EQ(s.stats.rejected_up, expected_up);
  // About the cap fraction (1 - cos 30 deg) / 2 = 6.7 % (crossings per area vary with the normal).
  EXPECT_NEAR(double(expected_up) / all.contacts.size(), (1 - std::cos(kPi / 6)) / 2, 0.03);
  bool underside = false;
  for (const Contact& k : s.contacts) {
    EXPECT_GT(angleBetween(Eigen::Vector3d::UnitZ(), k.position - c), kPi / 6 - 2.0 * kPi / 180);
    underside |= k.normal.z() < -0.9;
  }
  EXPECT_TRUE(underside);  // eq 95 only removes upward normals
  // A smooth sphere passes eq 96 almost everywhere.
  const ContactSet nb = extractContacts(vol, tv::handParams(vol), kInner, noFilters());
  ContactParams only96 = noFilters();
  only96.neighbour_consistency = true;
  const ContactSet nb96 = extractContacts(vol, tv::handParams(vol), kInner, only96);
  EXPECT_GT(nb96.contacts.size(), nb.contacts.size() * 95 / 100);
}

TEST(Contacts, SemiHorizontalOnPlaneTiltedAroundThetaUp) {
  for (double delta : {-0.01, 0.01}) {
    fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
    const double th = kPi / 6 + delta;  // normal's angle from up
    const Eigen::Vector3d n(std::sin(th) * std::cos(0.4), std::sin(th) * std::sin(0.4), std::cos(th));
    tv::fill(vol, tv::planeSdf(Eigen::Vector3d(0.0321, 0.0317, 0.0323), n), tv::constantWeight(10.f));
    const ContactSet s = extractContacts(vol, tv::handParams(vol), kInner, ContactParams{});
    ASSERT_GT(s.stats.crossings, 200u);
    if (delta < 0) {
      EXPECT_EQ(s.stats.rejected_up, s.stats.crossings);
      EXPECT_TRUE(s.contacts.empty());
    } else {
      EXPECT_EQ(s.stats.rejected_up, 0u);
      EXPECT_GT(s.contacts.size(), s.stats.crossings * 9 / 10);
    }
  }
}

TEST(Contacts, BoxEdgesRejectedFacesKept) {
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  const Eigen::Vector3d bc(0.0321, 0.0317, 0.0323), hs(0.0203, 0.0185, 0.0191);
  tv::fill(vol, tv::boxSdf(bc, hs), tv::constantWeight(10.f));
  const fusion::FusionParams fp = tv::handParams(vol);
  ContactParams no96;
  no96.neighbour_consistency = false;
  const ContactSet raw = extractContacts(vol, fp, kGrid, no96);
  const ContactSet s = extractContacts(vol, fp, kGrid, ContactParams{});
  EXPECT_GT(s.stats.rejected_neighbours, 0u);
  auto faceAngle = [](const Eigen::Vector3d& n) {  // angle to the nearest axis direction
    return std::acos(std::clamp(n.cwiseAbs().maxCoeff(), -1.0, 1.0));
  };
  // Distance to the nearest edge line of the box (over the faces' 2D cross-sections).
  auto edgeDistance = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = ((p - bc).cwiseAbs() - hs).cwiseAbs();
    double best = 1e9;
    for (int a = 0; a < 3; ++a) best = std::min(best, std::hypot(q[(a + 1) % 3], q[(a + 2) % 3]));
    return best;
  };
  size_t diagonal_raw = 0;
  for (const Contact& k : raw.contacts) diagonal_raw += faceAngle(k.normal) > 20 * kPi / 180;
  EXPECT_GT(diagonal_raw, 20u);  // the edges produce diagonal normals without eq 96
  for (const Contact& k : s.contacts) EXPECT_LT(faceAngle(k.normal), 10 * kPi / 180);

  // Every face crossing well away from the edges survives.
  size_t far = 0, far_kept = 0;
  for (const Contact& k : raw.contacts) {
    if (edgeDistance(k.position) < 3 * kVs) continue;
    ++far;
    for (const Contact& m : s.contacts)
      if (m.voxel == k.voxel && m.axis == k.axis) {
        ++far_kept;
        break;
      }
  }
  EXPECT_GT(far, 300u);
  EXPECT_EQ(far_kept, far);
}

TEST(Contacts, DeterministicForAnyThreadCount) {
  fusion::TsdfVolume vol = tv::makeVolume(kGrid, kVs, kXi);
  tv::fill(
      vol, tv::sphereSdf(Eigen::Vector3d(0.0321, 0.0318, 0.0324), 0.02),
      [](const Eigen::Vector3i& v, const Eigen::Vector3d&) { return float(5 + (v.x() * 7 + v.y() * 3 + v.z()) % 11); });
  const int before = threadCount();
  setThreadCount(1);
  const ContactSet a = extractContacts(vol, tv::handParams(vol), kGrid, ContactParams{});
  setThreadCount(2);
  const ContactSet b = extractContacts(vol, tv::handParams(vol), kGrid, ContactParams{});
  setThreadCount(before);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    EXPECT_EQ(a.contacts[i].position, b.contacts[i].position);
    EXPECT_EQ(a.contacts[i].gradient, b.contacts[i].gradient);
    EXPECT_EQ(a.contacts[i].gradient_var, b.contacts[i].gradient_var);
  }
  EXPECT_EQ(a.stats.toJson().dump(), b.stats.toJson().dump());
  EXPECT_EQ(a.stats.toJson()["kept"].get<size_t>(), a.contacts.size());
}
