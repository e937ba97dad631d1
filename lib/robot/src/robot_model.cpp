#include "probgrasp/robot/robot_model.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"

namespace probgrasp::robot {
namespace {

double num(const YAML::Node& n, const std::string& key, const std::string& src, const std::string& field) {
  if (!n[key]) throwDataError(src, field + "." + key, "missing");
  double v = 0;
  try {
    v = n[key].as<double>();
  } catch (const YAML::Exception&) {
    throwDataError(src, field + "." + key, "not a number");
  }
  if (!std::isfinite(v)) throwDataError(src, field + "." + key, "not finite");
  return v;
}

Eigen::Vector3d vec3(const YAML::Node& n, const std::string& key, const std::string& src, const std::string& field) {
  if (!n[key] || !n[key].IsSequence() || n[key].size() != 3) throwDataError(src, field + "." + key, "need 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    try {
      v[i] = n[key][i].as<double>();
    } catch (const YAML::Exception&) {
      throwDataError(src, field + "." + key, "not a number");
    }
  }
  return v;
}

Eigen::Isometry3d rotX(double a) { return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX())); }
Eigen::Isometry3d trans(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// Capsules along the DH links (Jaco: no published model). Body j is rigid after joint j's
// rotation; it carries the segment from its rotation origin to the next joint's rotation
// origin, i.e. (post_j * pre_{j+1}).translation() in body coordinates; stored in link j
// coordinates (link_j = body_j * post_j).
void autoCapsules(RobotModel& m, double radius, int min_gap) {
  const int n = m.dof();
  for (int j = 0; j < n; ++j) {
    const Eigen::Isometry3d next = (j + 1 < n) ? m.joints[j + 1].pre : m.T_last_flange;
    const Eigen::Vector3d end_body = (m.joints[j].post * next).translation();
    if (end_body.norm() < 1e-3) continue;  // zero-length link: nothing to model
    const Eigen::Isometry3d post_inv = m.joints[j].post.inverse();
    Capsule c;
    c.name = fmt::format("link{}", j + 1);
    c.frame = j + 1;
    c.p0 = post_inv * Eigen::Vector3d::Zero();
    c.p1 = post_inv * end_body;
    c.radius_m = radius;
    m.capsules.push_back(c);
  }
  for (size_t a = 0; a < m.capsules.size(); ++a)
    for (size_t b = a + 1; b < m.capsules.size(); ++b)
      if (std::abs(m.capsules[a].frame - m.capsules[b].frame) >= min_gap)
        m.collision_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
}

}  // namespace

Eigen::Isometry3d rpyTransform(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

Eigen::VectorXd RobotModel::lower() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[i].lower_rad;
  return v;
}
Eigen::VectorXd RobotModel::upper() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[i].upper_rad;
  return v;
}
Eigen::VectorXd RobotModel::maxVelocity() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[i].max_velocity_rad_s;
  return v;
}
Eigen::VectorXd RobotModel::maxAcceleration() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[i].max_acceleration_rad_s2;
  return v;
}

int RobotModel::frameId(const std::string& frame, const std::string& option) const {
  if (frame == "flange") return flangeId();
  if (frame == "base" || frame == "link0") return 0;
  for (size_t k = 0; k < frames.size(); ++k)
    if (frames[k].name == frame) return flangeId() + 1 + static_cast<int>(k);
  if (frame.rfind("link", 0) == 0) {
    try {
      const int i = std::stoi(frame.substr(4));
      if (i >= 0 && i <= dof()) return i;
    } catch (const std::exception&) {
    }
  }
  throwUsageError(option, fmt::format("unknown frame '{}' for robot {}", frame, name));
}

std::string RobotModel::frameName(int id) const {
  if (id == flangeId()) return "flange";
  if (id > flangeId()) return frames.at(id - flangeId() - 1).name;
  return fmt::format("link{}", id);
}

const std::string& mountedGripper(const RobotModel& m) {
  if (m.gripper.empty())
    throwUsageError("robot",
                    fmt::format("robot {} ({}) has no gripper config (no `gripper` key): grasp planning with it is "
                                "refused, since another robot's hand would be mounted; add configs/grippers/NAME.yaml "
                                "with the published dimensions of its hand and `gripper: NAME` to the robot file",
                                m.name, m.source.empty() ? "in memory" : m.source));
  return m.gripper;
}

void RobotModel::checkConfiguration(const Eigen::VectorXd& q, const std::string& option) const {
  if (q.size() != dof())
    throwUsageError(option, fmt::format("need {} joint values for {}, got {}", dof(), name, q.size()));
  for (int i = 0; i < q.size(); ++i)
    if (!std::isfinite(q[i])) throwUsageError(option, fmt::format("joint {} is not finite", i + 1));
}

RobotModel loadRobotModel(const std::string& path) {
  YAML::Node root;
  root = loadYamlFile(path);
  if (!root.IsMap()) throwDataError(path, "", "expected a map of robot parameters");
  // pose_repeatability_*: read by `handeye --robot` from the same file.
  refuseUnknownYamlKeys(
      root,
      {"name", "dh_convention", "joints", "flange", "frames", "gripper", "ready_rad", "capsule_padding_m", "capsules",
       "collision_pairs", "auto_capsules", "pose_repeatability_m", "pose_repeatability_rad"},
      path, "");
  RobotModel m;
  m.source = path;
  m.name = root["name"] ? root["name"].as<std::string>() : std::filesystem::path(path).stem().string();
  const std::string conv = root["dh_convention"] ? root["dh_convention"].as<std::string>() : "";
  if (conv == "modified")
    m.convention = DhConvention::kModified;
  else if (conv == "classic")
    m.convention = DhConvention::kClassic;
  else
    throwDataError(path, "dh_convention", "must be 'modified' or 'classic'");
  const YAML::Node js = root["joints"];
  if (!js || !js.IsSequence() || js.size() == 0) throwDataError(path, "joints", "need a non-empty list");
  for (size_t i = 0; i < js.size(); ++i) {
    const std::string f = fmt::format("joints[{}]", i);
    if (!js[i].IsMap()) throwDataError(path, f, "expected a map of DH parameters");
    refuseUnknownYamlKeys(js[i],
                          {"a_m", "d_m", "alpha_rad", "theta_offset_rad", "theta_sign", "lower_rad", "upper_rad",
                           "max_velocity_rad_s", "max_acceleration_rad_s2"},
                          path, f);
    Joint j;
    j.a_m = num(js[i], "a_m", path, f);
    j.d_m = num(js[i], "d_m", path, f);
    j.alpha_rad = num(js[i], "alpha_rad", path, f);
    j.theta_offset_rad = num(js[i], "theta_offset_rad", path, f);
    j.theta_sign = num(js[i], "theta_sign", path, f);
    if (j.theta_sign != 1.0 && j.theta_sign != -1.0) throwDataError(path, f + ".theta_sign", "must be 1 or -1");
    j.lower_rad = num(js[i], "lower_rad", path, f);
    j.upper_rad = num(js[i], "upper_rad", path, f);
    if (!(j.lower_rad < j.upper_rad)) throwDataError(path, f, "lower_rad must be below upper_rad");
    j.max_velocity_rad_s = num(js[i], "max_velocity_rad_s", path, f);
    j.max_acceleration_rad_s2 = num(js[i], "max_acceleration_rad_s2", path, f);
    if (j.max_velocity_rad_s <= 0 || j.max_acceleration_rad_s2 <= 0) throwDataError(path, f, "limits must be positive");
    if (m.convention == DhConvention::kModified) {
      j.pre = rotX(j.alpha_rad) * trans(j.a_m, 0, 0) * trans(0, 0, j.d_m);
    } else {
      j.post = trans(0, 0, j.d_m) * trans(j.a_m, 0, 0) * rotX(j.alpha_rad);
    }
    j.axis = Eigen::Vector3d::UnitZ();
    m.joints.push_back(j);
  }
  if (const YAML::Node fl = root["flange"]) {
    if (!fl.IsMap()) throwDataError(path, "flange", "expected a map {a_m, d_m, alpha_rad}");
    refuseUnknownYamlKeys(fl, {"a_m", "d_m", "alpha_rad"}, path, "flange");
    m.flange_a_m = num(fl, "a_m", path, "flange");
    m.flange_d_m = num(fl, "d_m", path, "flange");
    m.flange_alpha_rad = num(fl, "alpha_rad", path, "flange");
    m.T_last_flange = rotX(m.flange_alpha_rad) * trans(m.flange_a_m, 0, 0) * trans(0, 0, m.flange_d_m);
  }
  if (const YAML::Node fr = root["frames"]) {
    if (!fr.IsMap()) throwDataError(path, "frames", "expected a map NAME: {parent, xyz_m, rpy_rad}");
    for (const auto& kv : fr) {
      const std::string nm = kv.first.as<std::string>();
      const std::string f = "frames." + nm;
      if (!kv.second.IsMap()) throwDataError(path, f, "expected a map {parent, xyz_m, rpy_rad}");
      refuseUnknownYamlKeys(kv.second, {"parent", "xyz_m", "rpy_rad"}, path, f);
      if (kv.second["parent"] && kv.second["parent"].as<std::string>() != "flange")
        throwDataError(path, f + ".parent", "only 'flange' is supported");
      m.frames.push_back({nm, rpyTransform(vec3(kv.second, "xyz_m", path, f), vec3(kv.second, "rpy_rad", path, f))});
    }
  }
  if (const YAML::Node gr = root["gripper"]) {
    if (!gr.IsScalar() || gr.as<std::string>().empty()) throwDataError(path, "gripper", "need a gripper config name");
    m.gripper = gr.as<std::string>();
  }
  m.ready = Eigen::VectorXd::Zero(m.dof());
  if (const YAML::Node r = root["ready_rad"]) {
    if (!r.IsSequence() || static_cast<int>(r.size()) != m.dof())
      throwDataError(path, "ready_rad", "need one value per joint");
    for (int i = 0; i < m.dof(); ++i) m.ready[i] = r[i].as<double>();
  }
  const double pad = root["capsule_padding_m"] ? root["capsule_padding_m"].as<double>() : 0.0;
  if (!(pad >= 0) || !std::isfinite(pad)) throwDataError(path, "capsule_padding_m", "must be a finite number >= 0");
  if (const YAML::Node cs = root["capsules"]) {
    for (size_t i = 0; i < cs.size(); ++i) {
      const std::string f = fmt::format("capsules[{}]", i);
      if (!cs[i].IsMap()) throwDataError(path, f, "expected a map {name, frame, p0_m, p1_m, radius_m}");
      refuseUnknownYamlKeys(cs[i], {"name", "frame", "p0_m", "p1_m", "radius_m"}, path, f);
      Capsule c;
      c.name = cs[i]["name"] ? cs[i]["name"].as<std::string>() : f;
      if (!cs[i]["frame"]) throwDataError(path, f + ".frame", "missing");
      try {
        c.frame = m.frameId(cs[i]["frame"].as<std::string>(), f + ".frame");
      } catch (const UsageError& e) {
        throwDataError(path, f + ".frame", e.what());
      }
      c.p0 = vec3(cs[i], "p0_m", path, f);
      c.p1 = vec3(cs[i], "p1_m", path, f);
      const double radius = num(cs[i], "radius_m", path, f);
      if (radius < 0) throwDataError(path, f + ".radius_m", "must be >= 0");
      c.radius_m = radius + pad;
      m.capsules.push_back(c);
    }
    if (const YAML::Node ps = root["collision_pairs"]) {
      for (size_t i = 0; i < ps.size(); ++i) {
        if (!ps[i].IsSequence() || ps[i].size() != 2)
          throwDataError(path, fmt::format("collision_pairs[{}]", i), "need two names");
        const std::string a = ps[i][0].as<std::string>(), b = ps[i][1].as<std::string>();
        bool any = false;
        for (size_t x = 0; x < m.capsules.size(); ++x)
          for (size_t y = 0; y < m.capsules.size(); ++y)
            if (x != y && m.capsules[x].name.rfind(a, 0) == 0 && m.capsules[y].name.rfind(b, 0) == 0) {
              m.collision_pairs.emplace_back(static_cast<int>(x), static_cast<int>(y));
              any = true;
            }
        if (!any) throwDataError(path, fmt::format("collision_pairs[{}]", i), "matches no capsules");
      }
    }
  } else if (const YAML::Node ac = root["auto_capsules"]) {
    if (!ac.IsMap()) throwDataError(path, "auto_capsules", "expected a map {radius_m, min_index_gap}");
    refuseUnknownYamlKeys(ac, {"radius_m", "min_index_gap"}, path, "auto_capsules");
    const double radius = num(ac, "radius_m", path, "auto_capsules");
    if (radius < 0) throwDataError(path, "auto_capsules.radius_m", "must be >= 0");
    autoCapsules(m, radius + pad, ac["min_index_gap"] ? ac["min_index_gap"].as<int>() : 3);
  }
  return m;
}

RobotModel loadRobot(const std::string& name_or_path, const std::string& config_dir) {
  namespace fs = std::filesystem;
  const fs::path p(name_or_path);
  if (p.extension() == ".urdf") throwUsageError("robot", "a URDF needs base and tip links: use loadUrdfModel");
  if (p.extension() == ".yaml" || p.extension() == ".yml") {
    if (!fs::exists(p)) throwUsageError("robot", "no such file " + name_or_path);
    return loadRobotModel(name_or_path);
  }
  const fs::path cfg = fs::path(config_dir) / "robots" / (name_or_path + ".yaml");
  if (!fs::exists(cfg)) throwUsageError("robot", fmt::format("unknown robot '{}' (no {})", name_or_path, cfg.string()));
  return loadRobotModel(cfg.string());
}

Eigen::VectorXd randomConfiguration(const RobotModel& m, Rng& rng) {
  Eigen::VectorXd q(m.dof());
  for (int i = 0; i < m.dof(); ++i) q[i] = uniform(rng, m.joints[i].lower_rad, m.joints[i].upper_rad);
  return q;
}

}  // namespace probgrasp::robot
