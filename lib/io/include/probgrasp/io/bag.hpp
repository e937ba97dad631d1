#pragma once
// `bag:` datasets: ROS bag v2 files (RealSense recordings from realsense-viewer, or plain
// ROS recordings) read through Debian's rosbag_storage; LZ4 / BZ2 chunks are transparent.
//   bag:FILE.bag[?poses=FILE.csv][&pose_tolerance_s=0.02][&depth_topic=T&info_topic=T]
//               [&depth_unit_m=U][&pose_format=auto|joints&robot=R&handeye=X.yaml]
//               [&colour_topic=T][&colour_tolerance_s=0.01]
// Without depth_topic the RealSense layout is searched: /device_0/sensor_N/Depth_0/image/data
// (sensor_msgs/Image 16UC1 | mono16 | 32FC1), intrinsics .../Depth_0/info/camera_info and the
// depth unit /device_0/sensor_N/option/Depth Units/value (std_msgs/Float32, else 0.001).
// Poses (camera in world, T_W_C) come from `poses=` and are matched to each depth image's
// header stamp by nearest time within pose_tolerance_s; frames without a pose are skipped
// and reported (log + metadata extra "frames_without_pose"). Without `poses=` every frame
// has the identity pose. With pose_format=joints the file holds `t q1 .. qn` (joint angles
// [rad]) and the camera pose is resolved by the registered JointPoseResolver (the CLI's:
// base-to-flange forward kinematics of `robot` times the hand-eye T_E_C of `handeye`).
// Colour: /device_N/sensor_M/Color_0/image/data (or colour_topic), rgb8 / bgr8, attached to
// the depth frame with the nearest header stamp within colour_tolerance_s as
// DepthFrame::colour at the colour camera's own resolution (not registered to depth; the
// depth-to-colour extrinsics are reported in the metadata, see below). Extrinsics: each
// RealSense stream's .../tf/0 (geometry_msgs/Transform) is read as librealsense writes it,
// the stream's pose in the reference stream (p_ref = T p_stream); metadata extra
// "depth_to_colour" = T_colour_depth = tf(Color)^-1 tf(Depth) as "R row-major | t [m]".
// Only built with PROBGRASP_WITH_ROSBAG (PROBGRASP_HAS_ROSBAG).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "probgrasp/core/sequence.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::io {

/// Registers the `bag` kind with io::registerDatasetKind (idempotent).
void registerBagDatasetKind();

/// Opens a bag spec (what the registered opener calls). DataError for unreadable,
/// truncated or corrupt bags and missing topics; UsageError for bad parameters.
std::unique_ptr<Sequence> openBagDataset(const DatasetSpec& spec);

struct BagTopic {
  std::string topic;
  std::string datatype;  ///< e.g. sensor_msgs/Image
  size_t messages = 0;
};
/// Every topic of a bag with its type and message count.
std::vector<BagTopic> listBagTopics(const std::string& path);

struct TimedPose {
  double t_s = 0;  ///< same clock as the bag's header stamps [s]
  Transform T_W_C = Transform::Identity();
};

/// A timestamped pose file: one pose per line, comma- or space-separated, '#' comments,
/// a non-numeric first line (CSV header) ignored. Either 17 numbers `t m00 m01 .. m33`
/// (4x4 row-major camera-in-world) or 8 numbers `t x y z qx qy qz qw` (Hamilton
/// quaternion). Times in seconds, positions in metres; sorted by time on return.
/// DataError naming file and line for anything else.
std::vector<TimedPose> readTimedPoses(const std::string& path);

/// A joint-angle file (pose_format=joints): one row per line `t q1 .. qn`, same comment /
/// separator / header rules as readTimedPoses; every row the same n. Sorted by time.
struct TimedJoints {
  double t_s = 0;
  Eigen::VectorXd q_rad;
  int line = 0;  ///< in the file (for error messages)
};
std::vector<TimedJoints> readTimedJoints(const std::string& path);

/// lib/io does not depend on lib/robot: a program registers how joint angles become camera
/// poses. Given the spec (robot=, handeye=), the resolver returns the map q -> T_W_C; the map
/// receives "FILE: line N" for error messages. Both may throw DataError / UsageError.
using JointPoseResolver =
    std::function<std::function<Transform(const Eigen::VectorXd& q_rad, const std::string& where)>(const DatasetSpec&)>;
void setJointPoseResolver(JointPoseResolver resolver);
/// readTimedJoints(path) mapped through the registered resolver; UsageError when none is.
std::vector<TimedPose> resolveJointPoses(const std::string& path, const DatasetSpec& spec);

/// Index of the pose nearest to t within `tolerance_s`, or -1. `poses` sorted by time.
long nearestPose(const std::vector<TimedPose>& poses, double t, double tolerance_s);

}  // namespace probgrasp::io
