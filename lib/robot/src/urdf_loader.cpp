// URDF -> RobotModel with urdfdom: walks the chain from tip to base, folding fixed joints
// into the following joint's `pre` transform.
#include <algorithm>

#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {
namespace {
Eigen::Isometry3d toEigen(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  return T;
}
}  // namespace

RobotModel loadUrdfModel(const std::string& path, const std::string& base_link, const std::string& tip_link) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) throwDataError(path, "", "cannot parse URDF");
  std::vector<urdf::JointConstSharedPtr> chain;
  urdf::LinkConstSharedPtr link = model->getLink(tip_link);
  if (!link) throwDataError(path, "tip_link", "no link " + tip_link);
  while (link && link->name != base_link) {
    if (!link->parent_joint)
      throwDataError(path, "base_link", fmt::format("{} is not an ancestor of {}", base_link, tip_link));
    chain.push_back(link->parent_joint);
    link = link->getParent();
  }
  if (!link) throwDataError(path, "base_link", "no link " + base_link);
  std::reverse(chain.begin(), chain.end());
  RobotModel m;
  m.name = model->getName();
  m.source = path;
  m.convention = DhConvention::kUrdf;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  for (const auto& uj : chain) {
    const Eigen::Isometry3d origin = toEigen(uj->parent_to_joint_origin_transform);
    if (uj->type == urdf::Joint::FIXED) {
      pending = pending * origin;
      continue;
    }
    if (uj->type != urdf::Joint::REVOLUTE && uj->type != urdf::Joint::CONTINUOUS)
      throwDataError(path, "joint " + uj->name, "only revolute/continuous/fixed joints are supported");
    Joint j;
    j.pre = pending * origin;
    pending = Eigen::Isometry3d::Identity();
    j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z).normalized();
    if (uj->type == urdf::Joint::REVOLUTE && uj->limits) {
      j.lower_rad = uj->limits->lower;
      j.upper_rad = uj->limits->upper;
    } else {
      j.lower_rad = -2 * M_PI;
      j.upper_rad = 2 * M_PI;
    }
    if (uj->limits && uj->limits->velocity > 0) j.max_velocity_rad_s = uj->limits->velocity;
    m.joints.push_back(j);
  }
  if (m.joints.empty()) throwDataError(path, "", "chain has no movable joint");
  m.T_last_flange = pending;
  m.ready = Eigen::VectorXd::Zero(m.dof());
  return m;
}

}  // namespace probgrasp::robot
