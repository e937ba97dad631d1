#pragma once
// Hand-made scenes for the sim tests: one procedural object on the table.
#include <cmath>
#include <memory>
#include <string>

#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/sim/mass_properties.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim::test {

inline grasp::GripperModel pandaHand() {
  return grasp::loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
}

/// A box of `size` and `mass` standing on the table at (0.5, 0), its bottom on z = 0.
inline SimScene boxScene(const Eigen::Vector3d& size, double mass_kg) {
  SimScene s;
  SimObject o;
  o.kind = "box";
  o.size_m = size;
  o.mesh = std::make_shared<TriangleMesh>(geometry::makeBox(size));
  const MassProperties mp = meshMassProperties(*o.mesh, mass_kg, "box");
  o.mass_kg = mass_kg;
  o.com_O_m = mp.centroid_m;
  o.inertia_kg_m2 = mp.inertia_kg_m2;
  o.T_W_O.translation() = Eigen::Vector3d(0.5, 0.0, size.z() / 2);
  s.objects.push_back(o);
  s.target = 0;
  return s;
}

/// A prism of trapezoid cross-section: height 4 cm,
/// 6 cm long along y, top 2 cm wide along x, the two x faces leaning in by
/// `inclination_deg` from the vertical (0: a box), 0.1 kg, on the table at (0.5, 0).
inline SimScene wedgeScene(double inclination_deg) {
  const double h = 0.04, top = 0.02;
  const double bottom = top + 2 * h * std::tan(inclination_deg * M_PI / 180.0);
  SimScene s = boxScene(Eigen::Vector3d(bottom, 0.06, h), 0.1);
  SimObject& o = s.objects[0];
  o.kind = "wedge";
  auto mesh = std::make_shared<TriangleMesh>(*o.mesh);
  for (auto& v : mesh->vertices)
    if (v.z() > 0) v.x() *= static_cast<float>(top / bottom);
  o.mesh = mesh;
  const MassProperties mp = meshMassProperties(*o.mesh, 0.1, "wedge");
  o.com_O_m = mp.centroid_m;
  o.inertia_kg_m2 = mp.inertia_kg_m2;
  return s;
}

/// A top grasp: approach straight down (+z_tcp = -z), closing axis (+y_tcp) along world
/// x turned by `yaw_rad` about the vertical, TCP at `centre`.
inline Transform topGrasp(const Eigen::Vector3d& centre, double yaw_rad) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 1, 0);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  T.translation() = centre;
  return T;
}

}  // namespace probgrasp::sim::test
