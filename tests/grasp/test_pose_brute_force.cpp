// PoseResolver against eq 108-109 written out here by brute force, independently of
// lib/grasp: the half-circle frames from their definition, each gripper point mapped to
// the world (T q), read at its voxel through TsdfVolume::voxel with the eq 18 rule as
// THESIS-NOTES note 17 states it, the minimum, and the sum in long double. Over many random
// contact pairs on hand-built scenes and on fused YCB objects (datasets/ycb), through the
// volume and through a PoseValueGrid, with the planner's default shortcuts and one resolver
// carried from pair to pair: the same winner (approach angle), the same minimum and the
// same sum up to the long double sum's rounding.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "planner_test_scenes.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"
#include "probgrasp/synth/ycb_model.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;

namespace {

constexpr double kH = 0.00375;
// Sums closer than this are a tie for the brute force (its long double rounding is far
// below; the resolver's exact sums differ from the true sum by < n 2^-41).
constexpr double kTie = 1e-9;

GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

// Eq 18 as note 17 states it: outside the grid or never observed -> 0 (occupied),
// known-free -> 1, measured -> mu; measured with W below min_weight -> the low-weight rule.
double eq18(const fusion::TsdfVolume& vol, const Eigen::Vector3d& p_W, const PoseParams& pp) {
  const Eigen::Vector3d g = (p_W - vol.origin()) / vol.voxelSize();
  const Eigen::Vector3i ijk(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())),
                            static_cast<int>(std::floor(g.z())));
  const Eigen::Vector3i n = vol.voxelDims();
  if ((ijk.array() < 0).any() || (ijk.array() >= n.array()).any()) return pp.outside_is_occupied ? 0.0 : 1.0;
  const std::optional<fusion::VoxelValue> v = vol.voxel(ijk);
  if (!v) return 0.0;
  if (std::isnan(v->mu)) return 1.0;
  if (!(v->W > 0)) return 0.0;
  if (pp.min_weight > 0 && v->W < static_cast<float>(pp.min_weight)) {
    switch (pp.low_weight) {
      case PoseParams::LowWeightRule::Free:
        return 1.0;
      case PoseParams::LowWeightRule::MeanSign:
        return v->mu > 0 ? 1.0 : v->mu;
      case PoseParams::LowWeightRule::Probability: {
        // P(d < 0) for d ~ N(mu, 1/W)
        const double p_occ = 0.5 * std::erfc(v->mu * std::sqrt(0.5 * v->W));
        return p_occ < pp.max_occupied_probability ? 1.0 : v->mu;
      }
    }
  }
  return v->mu;
}

struct BruteForce {
  bool found = false;
  int k = -1;
  double min_value = 0;
  long double sum = 0;
  int near_ties = 0;  ///< free poses within 1e-6 of the winner's sum but not tied
};

BruteForce bruteForce(const fusion::TsdfVolume& vol, const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& p1,
                      const Eigen::Vector3d& p2, const PoseParams& pp) {
  BruteForce best;
  const Eigen::Vector3d y = (p1 - p2).normalized();
  Eigen::Vector3d u = pp.up - pp.up.dot(y) * y;
  if (u.norm() < 1e-6) return best;
  u.normalize();
  const Eigen::Vector3d h = y.cross(u);
  const int steps = static_cast<int>(std::lround(M_PI / pp.angle_step_rad));
  std::vector<long double> sums;
  for (int k = 0; k <= steps; ++k) {
    const double phi = k * pp.angle_step_rad;
    const Eigen::Vector3d z = std::cos(phi) * h - std::sin(phi) * u;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() << y.cross(z), y, z;
    T.translation() = 0.5 * (p1 + p2);
    double mn = std::numeric_limits<double>::infinity();
    long double sum = 0;
    for (const Eigen::Vector3d& q : pts) {
      const double v = eq18(vol, T * q, pp);
      mn = std::min(mn, v);
      sum += v;
    }
    if (!(mn > 0)) continue;  // eq 108
    sums.push_back(sum);
    // eq 109: the largest sum; ties to the approach closest to straight down, then smaller k
    const bool tie = best.found && std::abs(static_cast<double>(sum - best.sum)) <= kTie;
    const bool closer = std::abs(phi - M_PI / 2) < std::abs(best.k * pp.angle_step_rad - M_PI / 2) - 1e-12;
    if (!best.found || (!tie && sum > best.sum) || (tie && closer)) {
      best.found = true;
      best.k = k;
      best.min_value = mn;
      best.sum = sum;
    }
  }
  for (const long double s : sums) {
    const double d = std::abs(static_cast<double>(s - best.sum));
    best.near_ties += d > kTie && d < 1e-6;
  }
  return best;
}

struct Tally {
  int pairs = 0, found = 0, collided = 0, not_straight_down = 0, near_ties = 0;
};

// `pairs` random contact pairs: midpoints around `centre` (within `spread` [m]), closing
// axes within 25 deg of the horizontal, widths up to the gripper's opening.
void compare(const fusion::TsdfVolume& vol, const Eigen::Vector3d& centre, const Eigen::Vector3d& spread,
             const PoseParams& pp, int pairs, unsigned seed, Tally& tally) {
  const GripperSamples s = sampleGripper(panda(), panda().max_opening_m, vol.voxelSize());
  const PoseValueGrid grid(vol, vol.box(), pp);
  PoseResolver on_volume(vol, s, pp), on_grid(grid, s, pp);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), half_width(0.015, 0.038), az(0, 2 * M_PI), el(-0.44, 0.44);
  for (int t = 0; t < pairs; ++t) {
    const Eigen::Vector3d c = centre + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(spread);
    const double a = az(rng), e = el(rng);
    const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    const double w = half_width(rng);
    const Eigen::Vector3d p1 = c + w * d, p2 = c - w * d;
    const BruteForce ref = bruteForce(vol, s.points_tcp, p1, p2, pp);
    for (PoseResolver* r : {&on_volume, &on_grid}) {
      const ResolvedPose got = r->resolve(p1, p2);
      ASSERT_EQ(got.found, ref.found) << "pair " << t;
      if (!ref.found) continue;
      EXPECT_NEAR(got.approach_angle_rad, ref.k * pp.angle_step_rad, 1e-12) << "pair " << t;
      EXPECT_EQ(got.min_value, ref.min_value) << "pair " << t;
      EXPECT_NEAR(got.sum_value, static_cast<double>(ref.sum), kTie) << "pair " << t;
      // evaluate() gives the winner's numbers again.
      const PoseValue v = r->evaluate(got.T_W_tcp);
      EXPECT_EQ(v.min_value, got.min_value);
      EXPECT_EQ(v.sum_value, got.sum_value);
    }
    ++tally.pairs;
    tally.found += ref.found;
    tally.collided += !ref.found;
    tally.not_straight_down += ref.found && 2 * ref.k != static_cast<int>(std::lround(M_PI / pp.angle_step_rad));
    tally.near_ties += ref.near_ties;
  }
}

void expectInformative(const Tally& t) {
  // Both outcomes occur, and winners other than the straight-down tie-break (the sums decide).
  EXPECT_GT(t.found, t.pairs / 10);
  EXPECT_GT(t.collided, t.pairs / 10);
  EXPECT_GT(t.not_straight_down, t.pairs / 20);
  std::printf("pairs %d found %d collided %d winner not straight down %d near ties (1e-9..1e-6) %d\n", t.pairs, t.found,
              t.collided, t.not_straight_down, t.near_ties);
}

}  // namespace

TEST(PoseBruteForce, HandBuiltScenes) {
  const Eigen::AlignedBox3d world(Eigen::Vector3d(-0.15, -0.15, 0.0), Eigen::Vector3d(0.15, 0.15, 0.3));
  auto sdf = [](const Eigen::Vector3d& p) {
    return std::min({grasp_test::tableSdf(p, 0.02),
                     grasp_test::boxSdf(p, Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.02, 0.02, 0.03)),
                     grasp_test::cylinderSdf(p, Eigen::Vector3d(0.06, 0.03, 0.02), 0.015, 0.05)});
  };
  Tally tally;
  unsigned seed = 1;
  for (const double xi : {0.01125, 0.05}) {  // the simulation truncation, and a wide band (unsaturated sums)
    auto vol = grasp_test::analyticVolume(world, kH, xi, sdf);
    grasp_test::markUnknown(*vol,
                            Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, 0.05, 0.1), Eigen::Vector3d(0.0, 0.12, 0.2)));
    compare(*vol, Eigen::Vector3d(0.0, 0.0, 0.065), Eigen::Vector3d(0.01, 0.01, 0.025), PoseParams{}, 60, seed++,
            tally);
  }
  expectInformative(tally);
}

TEST(PoseBruteForce, FusedYcbScenes) {
  Tally tally;
  unsigned seed = 100;
  for (const char* name : {"YcbMustardBottle", "YcbTomatoSoupCan", "YcbBanana"}) {
    const synth::YcbModel m = synth::loadYcbModel(synth::findYcbObject(name, ""));
    const grasp_test::FusedScene fused = grasp_test::fuseObject(m.mesh, Transform::Identity());
    const fusion::TsdfVolume& vol = fused.volume();
    const Eigen::AlignedBox3d b = m.mesh.bounds();
    // The literal rule and the planner's low-weight rule (W below a few observations).
    PoseParams literal;
    literal.min_weight = 0;
    PoseParams gated;
    gated.min_weight = 4.0;
    for (const PoseParams& pp : {literal, gated})
      compare(vol, b.center() + Eigen::Vector3d(0, 0, 0.2 * b.sizes().z()),
              Eigen::Vector3d(0.005, 0.005, 0.3 * b.sizes().z()), pp, 25, seed++, tally);
  }
  expectInformative(tally);
}
