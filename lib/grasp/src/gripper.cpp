// The parallel-jaw gripper as boxes: finger motion, volume points and mesh (gripper.hpp).
#include "probgrasp/grasp/gripper.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::grasp {
namespace {

// Points (TCP frame) filling one box: n = max(1, round(size / spacing)) cells per axis, one
// point at each cell centre, so the points sit symmetrically in the box at (close to) the
// requested spacing and a box thinner than the spacing still gets one layer.
Eigen::Vector3i appendBoxPoints(const GripperBox& b, double spacing, std::vector<Eigen::Vector3d>& out) {
  int n[3];
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::lround(b.size_m[a] / spacing)));
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const Eigen::Vector3d local((i + 0.5) / n[0] - 0.5, (j + 0.5) / n[1] - 0.5, (k + 0.5) / n[2] - 0.5);
        out.push_back(b.T_tcp_box * local.cwiseProduct(b.size_m));
      }
  return {n[0], n[1], n[2]};
}

}  // namespace

std::vector<GripperBox> GripperModel::boxesAt(double opening_m) const {
  if (!(opening_m >= 0.0) || opening_m > max_opening_m + 1e-12)
    throwUsageError("opening",
                    "must be in [0, " + std::to_string(max_opening_m) + "] m, got " + std::to_string(opening_m));
  std::vector<GripperBox> out = boxes;
  for (GripperBox& b : out)
    if (b.finger != 0) b.T_tcp_box.pretranslate(Eigen::Vector3d(0, b.finger * opening_m / 2.0, 0));
  return out;
}

std::vector<Eigen::Vector3d> GripperModel::volumePoints(double opening_m, double spacing_m,
                                                        std::vector<Eigen::Vector3i>* lattice) const {
  if (!(spacing_m > 0.0)) throwUsageError("spacing", "must be > 0 m");
  std::vector<Eigen::Vector3d> pts;
  if (lattice) lattice->clear();
  for (const GripperBox& b : boxesAt(opening_m)) {
    const Eigen::Vector3i n = appendBoxPoints(b, spacing_m, pts);
    if (lattice) lattice->push_back(n);
  }
  return pts;
}

TriangleMesh GripperModel::mesh(double opening_m) const {
  TriangleMesh m;
  // Corner c has coordinate bit a set -> +size/2 along axis a; faces CCW seen from outside.
  static const int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const GripperBox& b : boxesAt(opening_m)) {
    const int base = static_cast<int>(m.vertices.size());
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d local((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5, (c & 4) ? 0.5 : -0.5);
      m.vertices.push_back((b.T_tcp_box * local.cwiseProduct(b.size_m)).cast<float>());
    }
    for (const auto& f : kFaces) {
      m.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
      m.triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
    }
  }
  return m;
}

nlohmann::json GripperModel::toJson() const {
  nlohmann::json j;
  j["name"] = name;
  j["source"] = source;
  j["max_opening_m"] = max_opening_m;
  j["finger_contact_length_m"] = finger_contact_length_m;
  j["finger_pad_width_m"] = finger_pad_width_m;
  j["finger_thickness_m"] = finger_thickness_m;
  auto pose = [](const Eigen::Isometry3d& T) {
    nlohmann::json p;
    p["position_m"] = {T.translation().x(), T.translation().y(), T.translation().z()};
    nlohmann::json r = nlohmann::json::array();
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) r.push_back(T.linear()(i, k));
    p["rotation"] = r;
    return p;
  };
  j["T_flange_tcp"] = pose(T_flange_tcp);
  auto list = [&](const std::vector<GripperBox>& from) {
    nlohmann::json bs = nlohmann::json::array();
    for (const GripperBox& b : from) {
      nlohmann::json e = pose(b.T_tcp_box);
      e["name"] = b.name;
      e["size_m"] = {b.size_m.x(), b.size_m.y(), b.size_m.z()};
      e["finger"] = b.finger;
      bs.push_back(e);
    }
    return bs;
  };
  j["boxes"] = list(boxes);
  j["wrist"] = list(wrist);
  return j;
}

}  // namespace probgrasp::grasp
