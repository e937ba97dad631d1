#include "probgrasp/robot/self_collision.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/core/error.hpp"

namespace probgrasp::robot {

double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1, Eigen::Vector3d* cp, Eigen::Vector3d* cq) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-14;
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) {
    s = t = 0;
  } else if (a <= kEps) {
    s = 0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      t = 0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Eigen::Vector3d c1 = p0 + s * d1, c2 = q0 + t * d2;
  if (cp) *cp = c1;
  if (cq) *cq = c2;
  return (c1 - c2).norm();
}

double capsuleDistance(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, double ra, const Eigen::Vector3d& b0,
                       const Eigen::Vector3d& b1, double rb) {
  return segmentSegmentDistance(a0, a1, b0, b1) - ra - rb;
}

SelfCollisionChecker::SelfCollisionChecker(const RobotModel& model, std::vector<PlaneObstacle> obstacles)
    : model_(model), obstacles_(std::move(obstacles)) {
  if (model_.capsules.size() > 64) throwDataError(model_.source, "capsules", "at most 64 capsules are supported");
}

void SelfCollisionChecker::capsuleInBase(const ChainPoses& poses, int capsule, Eigen::Vector3d& p0,
                                         Eigen::Vector3d& p1) const {
  const Capsule& c = model_.capsules[static_cast<size_t>(capsule)];
  const Eigen::Isometry3d& T = poses.T_B_frame[static_cast<size_t>(c.frame)];
  p0 = T * c.p0;
  p1 = T * c.p1;
}

double SelfCollisionChecker::pairDistance(const ChainPoses& poses, int pair) const {
  const auto [ia, ib] = model_.collision_pairs[static_cast<size_t>(pair)];
  Eigen::Vector3d a0, a1, b0, b1;
  capsuleInBase(poses, ia, a0, a1);
  capsuleInBase(poses, ib, b0, b1);
  return capsuleDistance(a0, a1, model_.capsules[static_cast<size_t>(ia)].radius_m, b0, b1,
                         model_.capsules[static_cast<size_t>(ib)].radius_m);
}

CollisionReport SelfCollisionChecker::checkPairs(const ChainPoses& poses) const {
  CollisionReport rep;
  // Capsules in the base frame, computed once.
  const size_t nc = model_.capsules.size();
  Eigen::Vector3d P0[64], P1[64];
  for (size_t i = 0; i < nc && i < 64; ++i) capsuleInBase(poses, static_cast<int>(i), P0[i], P1[i]);
  for (size_t k = 0; k < model_.collision_pairs.size(); ++k) {
    const auto [ia, ib] = model_.collision_pairs[k];
    const double d = capsuleDistance(P0[ia], P1[ia], model_.capsules[static_cast<size_t>(ia)].radius_m, P0[ib], P1[ib],
                                     model_.capsules[static_cast<size_t>(ib)].radius_m);
    if (d < rep.min_distance_m) {
      rep.min_distance_m = d;
      rep.pair = static_cast<int>(k);
    }
  }
  return rep;
}

double SelfCollisionChecker::obstacleDistance(const ChainPoses& poses) const {
  double best = std::numeric_limits<double>::infinity();
  for (const PlaneObstacle& o : obstacles_)
    for (size_t i = 0; i < model_.capsules.size(); ++i) {
      if (model_.capsules[i].frame < o.first_frame) continue;
      Eigen::Vector3d p0, p1;
      capsuleInBase(poses, static_cast<int>(i), p0, p1);
      best = std::min(best, std::min(p0.z(), p1.z()) - o.height_m - model_.capsules[i].radius_m);
    }
  return best;
}

CollisionReport SelfCollisionChecker::check(const ChainPoses& poses) const {
  CollisionReport rep = checkPairs(poses);
  const double d = obstacleDistance(poses);
  if (d < rep.min_distance_m) {
    rep.min_distance_m = d;
    rep.pair = -1;
  }
  return rep;
}

CollisionReport SelfCollisionChecker::check(const Eigen::VectorXd& q) const {
  return check(forwardKinematics(model_, q));
}

}  // namespace probgrasp::robot
