#pragma once
// Wireframes for the 3D scene: gripper boxes at grasp poses, camera frusta, and pose
// parsing for the JSON shapes the toolkit writes.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "builder.hpp"

namespace probgrasp::report {

/// Line segments (pairs of points) with one scalar per vertex.
struct Wireframe {
  std::vector<float> positions;  ///< xyz per vertex, 2 vertices per segment
  std::vector<float> values;     ///< one per vertex
  void segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double value);
  size_t vertices() const { return values.size(); }
};

/// {"position_m": [3], "rotation": [9 row-major]} (grasp JSON), {"T_W_C": [16]} or a bare
/// 16-array (row-major 4x4), {"position_m", "quaternion_xyzw"}; nullopt otherwise.
std::optional<Eigen::Isometry3d> poseFromJson(const nlohmann::json& j);

/// The 12 edges of a box (centre/axes `T`, full edge lengths `size`).
void addBoxEdges(Wireframe& w, const Eigen::Isometry3d& T, const Eigen::Vector3d& size, double value);

/// A camera frustum: apex at the camera, the image rectangle (width x height px, fx, fy,
/// cx, cy) at `depth_m` along +z of T_W_C.
void addFrustum(Wireframe& w, const Eigen::Isometry3d& T_W_C, double fx, double fy, double cx, double cy, int width,
                int height, double depth_m, double value);

/// Adds the wireframe as a "lines" layer coloured by its values over [lo, hi].
void addLinesLayer(ReportBuilder& b, const std::string& name, const Wireframe& w, const std::string& value_name,
                   double lo, double hi, const std::string& group);

/// Gripper wireframes at the grasps of a `grasp` result (or a replay's top grasp), values
/// = P_fc, labels "#rank P_fc" at the palm. Returns a note when the gripper model was not
/// found (then only the contact segments are drawn).
std::string addGraspLayers(ReportBuilder& b, const std::string& name, const nlohmann::json& grasps,
                           const std::string& gripper, const nlohmann::json& parameters);

}  // namespace probgrasp::report
