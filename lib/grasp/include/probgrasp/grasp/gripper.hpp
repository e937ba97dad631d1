#pragma once
// A parallel-jaw gripper as boxes (configs/grippers/*.yaml; the Panda hand's collision
// boxes from datasets/robots/panda/description).
//
// TCP frame (every grasp pose is this frame in world):
//   origin  = the grasp centre, midway between the two finger pads' contact surfaces;
//   +z      = approach direction (from the palm towards the object);
//   +y      = closing axis: finger "left" at +y, "right" at -y, contacts at +-width/2;
//   +x      = y cross z.
// Palm boxes are fixed in the TCP frame; finger boxes are given for a finger at opening 0
// and move along +-y by half the opening.
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::grasp {

struct GripperBox {
  std::string name;
  Eigen::Isometry3d T_tcp_box = Eigen::Isometry3d::Identity();  ///< box centre and axes
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();             ///< full edge lengths
  int finger = 0;  ///< 0 palm, +1 the +y finger, -1 the -y finger (mirrored)
};

struct GripperModel {
  std::string name;
  std::string source;  ///< file it came from
  double max_opening_m = 0.08;
  double finger_contact_length_m = 0.0185;  ///< pad length along the approach
  double finger_pad_width_m = 0.0175;       ///< pad width along x
  double finger_thickness_m = 0.0152;       ///< pad thickness along y (outside the contact surface)
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();  ///< mount on the robot flange
  std::vector<GripperBox> boxes;
  /// The wrist near the hand (the arm's last link and the flange), fixed in the TCP frame:
  /// not part of the eq 108 volume (it reaches beyond the fused workspace, where eq 108
  /// reads unknown as occupied); the planner checks it like the arm's capsules, against the
  /// support plane and the known occupied voxels (ExecutionParams::check_wrist).
  std::vector<GripperBox> wrist;

  /// The boxes at the given opening, in the TCP frame (fingers moved by +-opening/2).
  std::vector<GripperBox> boxesAt(double opening_m) const;
  /// Points filling the gripper volume at `opening_m`, on a grid of `spacing_m` in each box
  /// (box centres of spacing-sized cells; at least one point per box axis), TCP frame.
  /// `lattice`, when given, receives each box's point counts along its own x, y, z (the
  /// box's points are consecutive, x fastest).
  std::vector<Eigen::Vector3d> volumePoints(double opening_m, double spacing_m,
                                            std::vector<Eigen::Vector3i>* lattice = nullptr) const;
  /// The boxes as a closed triangle mesh (12 triangles each), TCP frame.
  TriangleMesh mesh(double opening_m) const;
  nlohmann::json toJson() const;
};

/// Reads configs/grippers/<name>.yaml; DataError naming the file and key on bad content.
GripperModel loadGripper(const std::string& yaml_path);
/// "panda_hand" from `config_dir`/grippers/, or a path to a .yaml.
GripperModel loadGripperByName(const std::string& name_or_path, const std::string& config_dir);

}  // namespace probgrasp::grasp
