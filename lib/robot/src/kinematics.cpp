#include "probgrasp/robot/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace probgrasp::robot {

void forwardKinematics(const RobotModel& m, const Eigen::VectorXd& q, ChainPoses& out) {
  const int n = m.dof();
  out.T_B_frame.resize(static_cast<size_t>(n + 2) + m.frames.size());
  out.axis_B.resize(static_cast<size_t>(n));
  out.origin_B.resize(static_cast<size_t>(n));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  out.T_B_frame[0] = T;
  for (int i = 0; i < n; ++i) {
    const Joint& j = m.joints[static_cast<size_t>(i)];
    T = T * j.pre;  // eq 73, one factor per joint
    out.axis_B[static_cast<size_t>(i)] = j.theta_sign * (T.linear() * j.axis);
    out.origin_B[static_cast<size_t>(i)] = T.translation();
    const double theta = j.theta_sign * q[i] + j.theta_offset_rad;
    T = T * Eigen::AngleAxisd(theta, j.axis) * j.post;
    out.T_B_frame[static_cast<size_t>(i + 1)] = T;
  }
  const Eigen::Isometry3d F = T * m.T_last_flange;
  out.T_B_frame[static_cast<size_t>(n + 1)] = F;
  for (size_t k = 0; k < m.frames.size(); ++k)
    out.T_B_frame[static_cast<size_t>(n + 2) + k] = F * m.frames[k].T_flange_frame;
}

ChainPoses forwardKinematics(const RobotModel& m, const Eigen::VectorXd& q) {
  ChainPoses p;
  forwardKinematics(m, q, p);
  return p;
}

Eigen::Isometry3d framePose(const RobotModel& m, const Eigen::VectorXd& q, int frame_id) {
  return forwardKinematics(m, q).T_B_frame.at(static_cast<size_t>(frame_id));
}

Eigen::MatrixXd jacobian(const RobotModel& m, const ChainPoses& poses, int frame_id) {
  const int n = m.dof();
  // Frames beyond the last link move with every joint; link i moves with joints 1..i.
  const int moving = frame_id > n ? n : frame_id;
  const Eigen::Vector3d p = poses.T_B_frame.at(static_cast<size_t>(frame_id)).translation();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n);
  for (int i = 0; i < moving; ++i) {
    const Eigen::Vector3d& z = poses.axis_B[static_cast<size_t>(i)];
    J.block<3, 1>(0, i) = z.cross(p - poses.origin_B[static_cast<size_t>(i)]);
    J.block<3, 1>(3, i) = z;
  }
  return J;
}

Eigen::MatrixXd jacobian(const RobotModel& m, const Eigen::VectorXd& q, int frame_id) {
  return jacobian(m, forwardKinematics(m, q), frame_id);
}

double manipulability(const Eigen::MatrixXd& J) {
  const Eigen::MatrixXd JJt = J * J.transpose();
  const double det = JJt.determinant();
  return det > 0 ? std::sqrt(det) : 0.0;
}

double jointLimitDistance(const RobotModel& m, const Eigen::VectorXd& q) {
  double d = INFINITY;
  for (int i = 0; i < m.dof(); ++i)
    d = std::min(
        {d, q[i] - m.joints[static_cast<size_t>(i)].lower_rad, m.joints[static_cast<size_t>(i)].upper_rad - q[i]});
  return d;
}

}  // namespace probgrasp::robot
