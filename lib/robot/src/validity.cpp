#include "probgrasp/robot/validity.hpp"

#include <cmath>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/kinematics.hpp"

namespace probgrasp::robot {
namespace {
// The reasons at a full configuration q; joint limits checked on the first limit_joints.
unsigned reasonsAt(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q, int limit_joints) {
  unsigned r = 0;
  if (nearJointLimit(m, q, p.limit_margin_rad, limit_joints)) r |= kNearJointLimit;
  const ChainPoses P = forwardKinematics(m, q);
  if (manipulability(jacobian(m, P, m.frameId(p.frame, "CollisionMapParams::frame"))) < p.min_manipulability)
    r |= kLowManipulability;
  const SelfCollisionChecker checker(m, tableObstacles(p));
  if (checker.checkPairs(P).colliding()) r |= kSelfCollision;
  if (checker.obstacleDistance(P) < 0) r |= kTableContact;
  return r;
}
}  // namespace

bool nearJointLimit(const RobotModel& m, const Eigen::VectorXd& q, double margin_rad, int joints) {
  const int n = joints < 0 ? m.dof() : joints;
  if (n > m.dof() || q.size() < n)
    throwUsageError(
        "q", fmt::format("{} joint values for a limit check of {} joints ({} has {})", q.size(), n, m.name, m.dof()));
  for (int j = 0; j < n; ++j)
    if (nearJointLimit(m.joints[static_cast<size_t>(j)], q[j], margin_rad)) return true;
  return false;
}

std::vector<PlaneObstacle> tableObstacles(const CollisionMapParams& p) {
  if (std::isfinite(p.table_height_m)) return {PlaneObstacle{p.table_height_m, 2}};
  return {};
}

Eigen::VectorXd mapConfiguration(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q6) {
  Eigen::VectorXd q = m.ready;
  for (int j = 0; j < kMapDims && j < q6.size(); ++j) q[j] = q6[j];
  if (m.dof() > kMapDims && std::isfinite(p.fixed_last_joint_rad)) q[kMapDims] = p.fixed_last_joint_rad;
  return q;
}

unsigned invalidityReasons(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q6) {
  return reasonsAt(m, p, mapConfiguration(m, p, q6), kMapDims);
}

bool configurationInvalid(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q6) {
  return invalidityReasons(m, p, q6) != 0;
}

std::string invalidityReasonName(unsigned reasons) {
  static const char* const names[4] = {"limit", "manipulability", "self_collision", "table"};
  std::string out;
  for (unsigned b = 0; b < 4; ++b)
    if (reasons & (1u << b)) out += (out.empty() ? "" : "+") + std::string(names[b]);
  return out.empty() ? "valid" : out;
}

unsigned solutionInvalidityReasons(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q) {
  m.checkConfiguration(q, "q");
  return reasonsAt(m, p, q, m.dof());
}

}  // namespace probgrasp::robot
