#pragma once
// A serial revolute arm (thesis eq 73-74): per joint a fixed transform before the
// rotation, the rotation about the local z axis by theta = sign*q + offset, and a fixed
// transform after it. Modified (Craig) DH puts Rx(alpha) Tx(a) Tz(d) before, classic DH
// puts Tz(d) Tx(a) Rx(alpha) after; a URDF joint has its origin before and nothing after.
// Models come from configs/robots/<name>.yaml (the published numbers) or a URDF.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/core/random.hpp"

namespace probgrasp::robot {

enum class DhConvention { kModified, kClassic, kUrdf };

struct Joint {
  // DH parameters as read (kept for the KDL cross-check); a [m], d [m], alpha [rad].
  double a_m = 0, d_m = 0, alpha_rad = 0;
  double theta_offset_rad = 0;
  double theta_sign = 1;  ///< theta = sign * q + offset
  double lower_rad = 0, upper_rad = 0;
  double max_velocity_rad_s = 1;
  double max_acceleration_rad_s2 = 1;
  Eigen::Isometry3d pre = Eigen::Isometry3d::Identity();   ///< fixed, before the rotation
  Eigen::Isometry3d post = Eigen::Isometry3d::Identity();  ///< fixed, after the rotation
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();         ///< local rotation axis (unit)
};

/// A capsule (segment p0-p1 swept by a sphere), fixed to one frame of the arm.
struct Capsule {
  std::string name;
  int frame = 0;  ///< 0 = base (link0), i = link i (after joint i), n+1+k = named frame k
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  double radius_m = 0;  ///< published radius plus padding
};

struct NamedFrame {
  std::string name;
  Eigen::Isometry3d T_flange_frame = Eigen::Isometry3d::Identity();
};

struct RobotModel {
  std::string name;
  std::string source;  ///< file it came from
  DhConvention convention = DhConvention::kModified;
  std::vector<Joint> joints;
  Eigen::Isometry3d T_last_flange = Eigen::Isometry3d::Identity();
  double flange_a_m = 0, flange_d_m = 0, flange_alpha_rad = 0;
  std::vector<NamedFrame> frames;  ///< hand, tool, camera, ... relative to the flange
  /// The gripper config mounted on the flange (configs/grippers/<gripper>.yaml; YAML key
  /// `gripper`); empty when the model has none (the Jaco: no KG-3 / KG-2 config yet).
  std::string gripper;
  Eigen::VectorXd ready;  ///< a named comfortable configuration [rad]
  std::vector<Capsule> capsules;
  std::vector<std::pair<int, int>> collision_pairs;  ///< indices into capsules

  int dof() const { return static_cast<int>(joints.size()); }
  Eigen::VectorXd lower() const;
  Eigen::VectorXd upper() const;
  Eigen::VectorXd maxVelocity() const;
  Eigen::VectorXd maxAcceleration() const;
  /// Frame id for "flange", a named frame ("tool", "camera", "hand") or "link<i>"; throws
  /// UsageError naming `option` when unknown.
  int frameId(const std::string& frame, const std::string& option = "frame") const;
  int flangeId() const { return dof() + 1; }
  std::string frameName(int id) const;
  /// Throws UsageError when q has the wrong size or a non-finite entry.
  void checkConfiguration(const Eigen::VectorXd& q, const std::string& option = "q") const;
};

/// The gripper config name mounted on m (m.gripper). UsageError naming the robot, its
/// file and the missing `gripper` key when it has none: grasp planning for a robot
/// without its own gripper config must refuse (another robot's hand would be mounted).
const std::string& mountedGripper(const RobotModel& m);

/// Loads configs/robots/<file>.yaml; DataError "file: field: what" on bad content.
RobotModel loadRobotModel(const std::string& yaml_path);

/// "panda" | "jaco7" | "jaco6" from `config_dir`/robots/, or a path to a .yaml / .urdf.
RobotModel loadRobot(const std::string& name_or_path, const std::string& config_dir);

/// Builds a model from a URDF chain base_link -> tip_link with urdfdom (joint origins and
/// axes; fixed joints folded into the next transform). No capsules are read from a URDF.
RobotModel loadUrdfModel(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link);

Eigen::Isometry3d rpyTransform(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// A configuration drawn uniformly within the joint limits (tests, benchmarks, sampling).
Eigen::VectorXd randomConfiguration(const RobotModel& m, Rng& rng);

}  // namespace probgrasp::robot
