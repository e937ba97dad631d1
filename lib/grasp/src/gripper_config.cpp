// Reading configs/grippers/*.yaml (format: configs/grippers/panda_hand.yaml).
#include <cmath>
#include <filesystem>
#include <set>

#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::grasp {
namespace {

struct Reader {
  const std::string& path;

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n || !n.IsScalar()) throwDataError(path, field, "expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throwDataError(path, field, "'" + n.as<std::string>() + "' is not a number");
    }
    if (!std::isfinite(v)) throwDataError(path, field, "must be finite");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (!(v > 0)) throwDataError(path, field, "must be > 0");
    return v;
  }
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& field) const {
    if (!n || !n.IsSequence() || n.size() != 3) throwDataError(path, field, "expected a list of 3 numbers");
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) v[a] = number(n[a], field + "[" + std::to_string(a) + "]");
    return v;
  }
  Eigen::Isometry3d pose(const YAML::Node& n, const std::string& xyz_key, const std::string& field) const {
    if (!n || !n.IsMap()) throwDataError(path, field, "expected a map with " + xyz_key + " and rpy_rad");
    return robot::rpyTransform(vec3(n[xyz_key], field + "." + xyz_key), vec3(n["rpy_rad"], field + ".rpy_rad"));
  }
  void onlyKeys(const YAML::Node& n, const std::set<std::string>& allowed, const std::string& field) const {
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) throwDataError(path, field.empty() ? k : field + "." + k, "unknown key");
    }
  }
  GripperBox box(const YAML::Node& n, const std::string& field, int finger) const {
    if (!n.IsMap()) throwDataError(path, field, "expected a map {name, centre_m, rpy_rad, size_m}");
    onlyKeys(n, {"name", "centre_m", "rpy_rad", "size_m"}, field);
    GripperBox b;
    b.name = n["name"] && n["name"].IsScalar() ? n["name"].as<std::string>() : field;
    b.T_tcp_box = pose(n, "centre_m", field);
    b.size_m = vec3(n["size_m"], field + ".size_m");
    for (int a = 0; a < 3; ++a)
      if (!(b.size_m[a] > 0)) throwDataError(path, field + ".size_m", "every edge must be > 0 m");
    b.finger = finger;
    return b;
  }
};

// The -y finger as the mirror image y -> -y of the +y finger: S T S with S = diag(1, -1, 1)
// keeps a proper rotation (det(S R S) = det R) and, boxes being symmetric, is exactly the
// reflected box.
GripperBox mirrored(const GripperBox& b) {
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
  GripperBox m = b;
  m.T_tcp_box.linear() = S * b.T_tcp_box.linear() * S;
  m.T_tcp_box.translation() = S * b.T_tcp_box.translation();
  m.finger = -1;
  return m;
}

}  // namespace

GripperModel loadGripper(const std::string& yaml_path) {
  if (!std::filesystem::exists(yaml_path)) throwDataError(yaml_path, "", "gripper file not found");
  YAML::Node root;
  root = loadYamlFile(yaml_path);
  if (!root.IsMap()) throwDataError(yaml_path, "", "expected a map of gripper parameters");
  const Reader r{yaml_path};
  r.onlyKeys(root,
             {"name", "max_opening_m", "finger_contact_length_m", "finger_pad_width_m", "finger_thickness_m",
              "T_flange_tcp", "palm", "fingers", "wrist"},
             "");
  GripperModel g;
  g.source = yaml_path;
  if (!root["name"] || !root["name"].IsScalar()) throwDataError(yaml_path, "name", "missing");
  g.name = root["name"].as<std::string>();
  g.max_opening_m = r.positive(root["max_opening_m"], "max_opening_m");
  g.finger_contact_length_m = r.positive(root["finger_contact_length_m"], "finger_contact_length_m");
  g.finger_pad_width_m = r.positive(root["finger_pad_width_m"], "finger_pad_width_m");
  g.finger_thickness_m = r.positive(root["finger_thickness_m"], "finger_thickness_m");
  if (root["T_flange_tcp"]) r.onlyKeys(root["T_flange_tcp"], {"xyz_m", "rpy_rad"}, "T_flange_tcp");
  g.T_flange_tcp = r.pose(root["T_flange_tcp"], "xyz_m", "T_flange_tcp");
  for (const char* key : {"palm", "fingers"})
    if (!root[key] || !root[key].IsSequence() || root[key].size() == 0)
      throwDataError(yaml_path, key, "expected a non-empty list of boxes");
  for (size_t i = 0; i < root["palm"].size(); ++i)
    g.boxes.push_back(r.box(root["palm"][i], "palm[" + std::to_string(i) + "]", 0));
  std::vector<GripperBox> left;
  for (size_t i = 0; i < root["fingers"].size(); ++i)
    left.push_back(r.box(root["fingers"][i], "fingers[" + std::to_string(i) + "]", +1));
  for (const GripperBox& b : left) g.boxes.push_back(b);
  for (const GripperBox& b : left) g.boxes.push_back(mirrored(b));
  if (root["wrist"]) {
    if (!root["wrist"].IsSequence()) throwDataError(yaml_path, "wrist", "expected a list of boxes");
    for (size_t i = 0; i < root["wrist"].size(); ++i)
      g.wrist.push_back(r.box(root["wrist"][i], "wrist[" + std::to_string(i) + "]", 0));
  }
  return g;
}

GripperModel loadGripperByName(const std::string& name_or_path, const std::string& config_dir) {
  namespace fs = std::filesystem;
  const fs::path p(name_or_path);
  if (p.extension() == ".yaml" || p.extension() == ".yml") return loadGripper(name_or_path);
  const fs::path cfg = fs::path(config_dir) / "grippers" / (name_or_path + ".yaml");
  if (!fs::exists(cfg)) throwUsageError("gripper", "unknown gripper '" + name_or_path + "' (no " + cfg.string() + ")");
  return loadGripper(cfg.string());
}

}  // namespace probgrasp::grasp
