// Wireframe geometry for the report's 3D scene (scene_geometry.hpp).
#include "scene_geometry.hpp"

#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/gripper.hpp"

namespace probgrasp::report {
namespace {

std::optional<Eigen::Vector3d> vec3(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) return std::nullopt;
  for (const auto& v : j)
    if (!v.is_number()) return std::nullopt;
  return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

std::optional<Eigen::Isometry3d> from16(const nlohmann::json& j) {
  // probgrasp's toJson(Transform) writes four rows of four (nbv, sim); others write 16 flat.
  if (j.is_array() && j.size() == 4 && j[0].is_array()) {
    nlohmann::json flat = nlohmann::json::array();
    for (const auto& row : j) {
      if (!row.is_array() || row.size() != 4) return std::nullopt;
      for (const auto& v : row) flat.push_back(v);
    }
    return from16(flat);
  }
  if (!j.is_array() || j.size() != 16) return std::nullopt;
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!j[static_cast<size_t>(i)].is_number()) return std::nullopt;
    m(i / 4, i % 4) = j[static_cast<size_t>(i)].get<double>();
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = m;
  return T;
}

}  // namespace

void Wireframe::segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double value) {
  for (const Eigen::Vector3d* p : {&a, &b}) {
    positions.insert(positions.end(),
                     {static_cast<float>(p->x()), static_cast<float>(p->y()), static_cast<float>(p->z())});
    values.push_back(static_cast<float>(value));
  }
}

std::optional<Eigen::Isometry3d> poseFromJson(const nlohmann::json& j) {
  if (auto T = from16(j)) return T;
  if (!j.is_object()) return std::nullopt;
  for (const char* k : {"T_W_C", "T_W_tcp", "matrix"})
    if (j.contains(k))
      if (auto T = from16(j[k])) return T;
  if (j.contains("pose")) return poseFromJson(j["pose"]);
  std::optional<Eigen::Vector3d> t;
  for (const char* k : {"position_m", "position"})
    if (j.contains(k)) t = vec3(j[k]);
  if (!t) return std::nullopt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = *t;
  if (j.contains("rotation") && j["rotation"].is_array() && j["rotation"].size() == 9) {
    Eigen::Matrix3d R;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = j["rotation"][static_cast<size_t>(i)].get<double>();
    T.linear() = R;
  } else if (j.contains("quaternion_xyzw") && j["quaternion_xyzw"].is_array() && j["quaternion_xyzw"].size() == 4) {
    const auto& q = j["quaternion_xyzw"];
    T.linear() = Eigen::Quaterniond(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>())
                     .normalized()
                     .toRotationMatrix();
  }
  return T;
}

void addBoxEdges(Wireframe& w, const Eigen::Isometry3d& T, const Eigen::Vector3d& size, double value) {
  Eigen::Vector3d c[8];
  for (int i = 0; i < 8; ++i)
    c[i] = T * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                               (i & 4 ? 0.5 : -0.5) * size.z());
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if (!(i & bit)) w.segment(c[i], c[i | bit], value);
}

void addFrustum(Wireframe& w, const Eigen::Isometry3d& T_W_C, double fx, double fy, double cx, double cy, int width,
                int height, double depth_m, double value) {
  const Eigen::Vector3d apex = T_W_C.translation();
  Eigen::Vector3d c[4];
  const double us[4] = {-0.5, width - 0.5, width - 0.5, -0.5}, vs[4] = {-0.5, -0.5, height - 0.5, height - 0.5};
  for (int i = 0; i < 4; ++i)
    c[i] = T_W_C * Eigen::Vector3d((us[i] - cx) / fx * depth_m, (vs[i] - cy) / fy * depth_m, depth_m);
  for (int i = 0; i < 4; ++i) {
    w.segment(apex, c[i], value);
    w.segment(c[i], c[(i + 1) % 4], value);
  }
}

void addLinesLayer(ReportBuilder& b, const std::string& name, const Wireframe& w, const std::string& value_name,
                   double lo, double hi, const std::string& group) {
  if (w.vertices() == 0) return;
  b.addLayer({{"name", name},
              {"kind", "lines"},
              {"group", group},
              {"count", w.vertices()},
              {"position", b.addFloats(w.positions)},
              {"value", b.addFloats(w.values)},
              {"value_name", value_name},
              {"range", {lo, hi}}});
}

std::string addGraspLayers(ReportBuilder& b, const std::string& name, const nlohmann::json& grasps,
                           const std::string& gripper_name, const nlohmann::json& parameters) {
  std::string note;
  std::optional<grasp::GripperModel> gripper;
  try {
    if (!gripper_name.empty()) gripper = grasp::loadGripperByName(gripper_name, b.params().config_dir);
  } catch (const Error& e) {
    note = std::string("gripper model not found (") + e.what() + "): grasps drawn as contact segments only";
  }
  if (gripper_name.empty()) note = "no gripper named in the result: grasps drawn as contact segments only";
  const nlohmann::json poses =
      parameters.is_object() ? parameters.value("poses", nlohmann::json::object()) : nlohmann::json::object();
  const bool open_to_max = poses.value("open_to_max", false);
  const double margin = poses.value("opening_margin_m", 0.0);
  Wireframe w;
  nlohmann::json labels = nlohmann::json::array();
  size_t rank = 0;
  for (const auto& g : grasps) {
    ++rank;
    const auto T = poseFromJson(g);
    if (!T) continue;
    const double p_fc = g.value("p_fc", 0.0);
    const double width = g.value("width_m", 0.0);
    if (gripper) {
      const double opening =
          open_to_max ? gripper->max_opening_m : std::min(gripper->max_opening_m, width + 2 * margin);
      for (const auto& box : gripper->boxesAt(std::max(0.0, opening)))
        addBoxEdges(w, *T * box.T_tcp_box, box.size_m, p_fc);
    }
    if (g.contains("contacts") && g["contacts"].is_array() && g["contacts"].size() == 2) {
      const auto a = vec3(g["contacts"][0].value("position_m", nlohmann::json())),
                 c = vec3(g["contacts"][1].value("position_m", nlohmann::json()));
      if (a && c) w.segment(*a, *c, p_fc);
    }
    // The label sits behind the palm, on the approach axis (+z of the TCP frame).
    const Eigen::Vector3d at = *T * Eigen::Vector3d(0, 0, -0.09);
    char text[64];
    std::snprintf(text, sizeof(text), "#%zu %.3f", rank, p_fc);
    labels.push_back({{"text", text}, {"position", {at.x(), at.y(), at.z()}}, {"value", p_fc}});
  }
  addLinesLayer(b, name + " (grippers)", w, "P_fc", 0.0, 1.0, name);
  if (!labels.empty())
    b.addLayer({{"name", name + " (labels)"},
                {"kind", "labels"},
                {"group", name},
                {"labels", labels},
                {"value_name", "P_fc"},
                {"range", {0.0, 1.0}}});
  return note;
}

}  // namespace probgrasp::report
