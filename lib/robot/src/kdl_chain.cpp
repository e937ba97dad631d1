#include "probgrasp/robot/kdl_chain.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::robot {
namespace {
KDL::Frame toKdl(const Eigen::Isometry3d& T) {
  KDL::Frame F;
  for (int r = 0; r < 3; ++r) {
    F.p(r) = T.translation()[r];
    for (int c = 0; c < 3; ++c) F.M(r, c) = T.linear()(r, c);
  }
  return F;
}
}  // namespace

Eigen::Isometry3d kdlFramePose(const RobotModel& m, const Eigen::VectorXd& q, int frame_id) {
  if (frame_id <= m.dof()) throwUsageError("frame", "kdlFramePose supports the flange and named frames");
  KDL::Chain chain;
  for (const Joint& j : m.joints) {
    const KDL::Vector axis(0, 0, j.theta_sign);
    switch (m.convention) {
      case DhConvention::kModified:
        // Craig: Rx(alpha) Tx(a) Rz(theta) Tz(d); KDL's DH_Craig1989 with theta = offset, then
        // a pure rotation joint about z.
        chain.addSegment(
            KDL::Segment(KDL::Joint(KDL::Joint::Fixed), KDL::Frame::DH_Craig1989(j.a_m, j.alpha_rad, j.d_m, 0.0)));
        chain.addSegment(KDL::Segment(KDL::Joint(KDL::Vector::Zero(), axis, KDL::Joint::RotAxis),
                                      KDL::Frame(KDL::Rotation::RotZ(j.theta_offset_rad))));
        break;
      case DhConvention::kClassic:
        chain.addSegment(KDL::Segment(KDL::Joint(KDL::Vector::Zero(), axis, KDL::Joint::RotAxis),
                                      KDL::Frame::DH(j.a_m, j.alpha_rad, j.d_m, j.theta_offset_rad)));
        break;
      case DhConvention::kUrdf:
        chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), toKdl(j.pre)));
        chain.addSegment(
            KDL::Segment(KDL::Joint(KDL::Vector::Zero(), KDL::Vector(j.axis.x(), j.axis.y(), j.axis.z()) * j.theta_sign,
                                    KDL::Joint::RotAxis),
                         toKdl(j.post)));
        break;
    }
  }
  if (m.convention == DhConvention::kUrdf)
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), toKdl(m.T_last_flange)));
  else
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed),
                                  KDL::Frame::DH_Craig1989(m.flange_a_m, m.flange_alpha_rad, m.flange_d_m, 0.0)));
  if (frame_id > m.flangeId())
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed),
                                  toKdl(m.frames.at(static_cast<size_t>(frame_id - m.flangeId() - 1)).T_flange_frame)));
  KDL::JntArray jq(chain.getNrOfJoints());
  for (int i = 0; i < m.dof(); ++i) jq(static_cast<unsigned>(i)) = q[i];
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::Frame F;
  if (fk.JntToCart(jq, F) < 0) throw DataError("KDL forward kinematics failed");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    T.translation()[r] = F.p(r);
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
  }
  return T;
}

}  // namespace probgrasp::robot
