// Smooth, seeded, systematic camera-pose errors along a trajectory (pose_drift.hpp).
#include "probgrasp/synth/pose_drift.hpp"

#include "probgrasp/core/random.hpp"

namespace probgrasp::synth {
namespace {

constexpr std::uint64_t kDriftStream = 0x6472696674ULL;  // "drift"

Eigen::Vector3d unitVector(Rng& rng) {
  for (;;) {
    const Eigen::Vector3d v(standardNormal(rng), standardNormal(rng), standardNormal(rng));
    if (v.norm() > 1e-6) return v.normalized();
  }
}

/// Unit direction at s in [0, 1], blending a (s = 0) into b (s = 1); a . b >= 0 by construction.
Eigen::Vector3d blend(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  return ((1 - s) * a + s * b).normalized();
}

}  // namespace

PoseError poseDrift(const PoseDriftParams& p, size_t i, size_t n) {
  PoseError e;
  if (!p.enabled() || n < 2 || i == 0) return e;
  Rng rng = makeRng(p.seed, kDriftStream);
  Eigen::Vector3d t0 = unitVector(rng), t1 = unitVector(rng), a0 = unitVector(rng), a1 = unitVector(rng);
  if (t0.dot(t1) < 0) t1 = -t1;  // keeps the blend away from zero
  if (a0.dot(a1) < 0) a1 = -a1;
  const double s = std::min(1.0, static_cast<double>(i) / static_cast<double>(n - 1));
  const double w = s * s * (3 - 2 * s);
  e.translation_m = p.max_translation_m * w * blend(t0, t1, s);
  e.rotation = Eigen::AngleAxisd(p.max_rotation_rad * w, blend(a0, a1, s)).toRotationMatrix();
  return e;
}

Transform applyPoseError(const Transform& T_true, const PoseError& e) {
  Transform T = T_true;
  T.linear() = e.rotation * T_true.linear();
  T.translation() = T_true.translation() + e.translation_m;
  return T;
}

std::vector<Transform> driftPoses(const std::vector<Transform>& truth, const PoseDriftParams& p) {
  std::vector<Transform> out;
  out.reserve(truth.size());
  for (size_t i = 0; i < truth.size(); ++i) out.push_back(applyPoseError(truth[i], poseDrift(p, i, truth.size())));
  return out;
}

}  // namespace probgrasp::synth
