// Registers every dataset kind this build supports with io::openDataset, once, at start-up
// (robi and dir are built into lib/io; synth and bag live in other modules), and the
// joint-angle pose resolver of bag: (pose_format=joints), which needs lib/robot.
#include "dataset_kinds.hpp"

#include "cli_common.hpp"

#if PROBGRASP_HAS_SYNTH
#include "probgrasp/synth/synth.hpp"
#endif
#if PROBGRASP_HAS_ROSBAG
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/io/bag.hpp"
#if PROBGRASP_HAS_ROBOT
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/robot_model.hpp"
#endif
#endif

namespace probgrasp::cli {
namespace {

#if PROBGRASP_HAS_ROSBAG && PROBGRASP_HAS_ROBOT
/// T_E_C (camera in flange) from the YAML `probgrasp handeye` writes: `parent: flange` and
/// the 4x4 `matrix` (row-major). An eye-to-hand file (parent: base) is refused: the camera
/// does not move with the arm, so joint angles do not give its pose.
Transform readHandEye(const std::string& path) {
  YAML::Node root;
  root = loadYamlFile(path);
  const std::string parent = root["parent"] ? root["parent"].as<std::string>("") : "";
  if (parent != "flange")
    throwDataError(path, "parent",
                   "'" + parent + "': joint-angle poses need an eye-in-hand calibration (parent: flange)");
  const YAML::Node m = root["matrix"];
  if (!m || !m.IsSequence() || m.size() != 4) throwDataError(path, "matrix", "expected 4 rows of 4 numbers");
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i) {
    if (!m[i].IsSequence() || m[i].size() != 4)
      throwDataError(path, fmt::format("matrix[{}]", i), "expected 4 numbers");
    for (int j = 0; j < 4; ++j) {
      try {
        M(i, j) = m[i][j].as<double>();
      } catch (const YAML::Exception&) {
        throwDataError(path, fmt::format("matrix[{}][{}]", i, j), "not a number");
      }
    }
  }
  return makeRigidTransform(M, path, "matrix");
}

/// pose_format=joints: T_W_C = T_B_E(q) * T_E_C, world = the robot base (thesis eq 15).
io::JointPoseResolver jointPoseResolver() {
  return [](const io::DatasetSpec& spec) {
    if (!spec.has("robot")) throwUsageError("bag: robot", "pose_format=joints needs robot=panda|jaco7|jaco6|FILE");
    if (!spec.has("handeye"))
      throwUsageError("bag: handeye", "pose_format=joints needs handeye=X.yaml (probgrasp handeye)");
    auto model = std::make_shared<robot::RobotModel>(robot::loadRobot(spec.get("robot"), configDir()));
    const Transform T_E_C = readHandEye(spec.get("handeye"));
    return std::function<Transform(const Eigen::VectorXd&, const std::string&)>(
        [model, T_E_C](const Eigen::VectorXd& q, const std::string& where) -> Transform {
          if (q.size() != model->dof())
            throwDataError(where, "joints",
                           fmt::format("{} joint angles, robot {} has {}", q.size(), model->name, model->dof()));
          return robot::framePose(*model, q, model->flangeId()) * T_E_C;
        });
  };
}
#endif

}  // namespace

void registerDatasetKinds() {
#if PROBGRASP_HAS_SYNTH
  synth::registerDatasetKind();
#endif
#if PROBGRASP_HAS_ROSBAG
  io::registerBagDatasetKind();
#if PROBGRASP_HAS_ROBOT
  io::setJointPoseResolver(jointPoseResolver());
#endif
#endif
}

}  // namespace probgrasp::cli
