// Mass properties against the closed forms of a box and of a regular N-gon prism
// (the cylinder mesh), and the parallel-axis shift.
#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/sim/mass_properties.hpp"

namespace probgrasp::sim {
namespace {

TEST(MassProperties, BoxMatchesClosedForm) {
  const Eigen::Vector3d s(0.05, 0.06, 0.12);
  const double m = 0.3;
  const auto mp = meshMassProperties(geometry::makeBox(s), m, "box");
  EXPECT_NEAR(mp.volume_m3, s.prod(), 1e-6 * s.prod());  // float vertices
  EXPECT_NEAR(mp.centroid_m.norm(), 0.0, 1e-9);
  EXPECT_NEAR(mp.inertia_kg_m2(0, 0), m * (s.y() * s.y() + s.z() * s.z()) / 12, 1e-10);
  EXPECT_NEAR(mp.inertia_kg_m2(1, 1), m * (s.x() * s.x() + s.z() * s.z()) / 12, 1e-10);
  EXPECT_NEAR(mp.inertia_kg_m2(2, 2), m * (s.x() * s.x() + s.y() * s.y()) / 12, 1e-10);
  EXPECT_NEAR(mp.inertia_kg_m2(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(mp.inertia_kg_m2(1, 2), 0.0, 1e-12);
}

TEST(MassProperties, CylinderMeshMatchesThePrismAndTheCylinder) {
  const double r = 0.03, h = 0.1, m = 0.2;
  for (int n : {6, 48}) {
    const auto mp = meshMassProperties(geometry::makeCylinder(r, h, n), m, "cylinder");
    // Regular n-gon of circumradius r: area n/2 r^2 sin(2 pi / n); polar moment per mass
    // r^2 / 6 (1 + 2 cos^2(pi / n)); Ix = Iy = half of it plus h^2 / 12.
    const double area = n / 2.0 * r * r * std::sin(2 * M_PI / n);
    EXPECT_NEAR(mp.volume_m3, area * h, 1e-6 * area * h);
    const double polar = r * r / 6.0 * (1 + 2 * std::pow(std::cos(M_PI / n), 2));
    EXPECT_NEAR(mp.inertia_kg_m2(2, 2), m * polar, 1e-10);
    EXPECT_NEAR(mp.inertia_kg_m2(0, 0), m * (polar / 2 + h * h / 12), 1e-10);
    EXPECT_NEAR(mp.inertia_kg_m2(1, 1), m * (polar / 2 + h * h / 12), 1e-10);
  }
  // Many segments: the solid cylinder's m r^2 / 2 and m (3 r^2 + h^2) / 12 within 0.5 %.
  const auto mp = meshMassProperties(geometry::makeCylinder(r, h, 256), m, "cylinder");
  EXPECT_NEAR(mp.inertia_kg_m2(2, 2), m * r * r / 2, 0.005 * m * r * r / 2);
  EXPECT_NEAR(mp.inertia_kg_m2(0, 0), m * (3 * r * r + h * h) / 12, 0.005 * m * (3 * r * r + h * h) / 12);
}

TEST(MassProperties, ParallelAxisShiftAndOffsetMesh) {
  const Eigen::Vector3d s(0.04, 0.04, 0.04);
  Transform T = Transform::Identity();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  const double m = 0.5;
  const auto moved = meshMassProperties(geometry::makeBox(s).transformed(T), m, "box");
  EXPECT_NEAR((moved.centroid_m - T.translation()).norm(), 0.0, 1e-7);
  EXPECT_NEAR(moved.inertia_kg_m2(0, 0), m * 2 * 0.04 * 0.04 / 12, 1e-8);
  const Eigen::Vector3d ref = T.translation() + Eigen::Vector3d(0, 0, 0.01);
  const auto shifted = meshMassProperties(geometry::makeBox(s).transformed(T), m, "box", &ref);
  EXPECT_NEAR(shifted.inertia_kg_m2(0, 0), m * 2 * 0.04 * 0.04 / 12 + m * 0.01 * 0.01, 1e-8);
  EXPECT_NEAR(shifted.inertia_kg_m2(2, 2), m * 2 * 0.04 * 0.04 / 12, 1e-8);
}

TEST(MassProperties, BadInputIsAnError) {
  TriangleMesh inward = geometry::makeBox(Eigen::Vector3d(0.1, 0.1, 0.1));
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  EXPECT_THROW(meshMassProperties(inward, 1.0, "inward"), DataError);
  EXPECT_THROW(meshMassProperties(geometry::makeBox(Eigen::Vector3d(0.1, 0.1, 0.1)), 0.0, "zero"), DataError);
  EXPECT_THROW(meshMassProperties(TriangleMesh{}, 1.0, "empty"), DataError);
}

}  // namespace
}  // namespace probgrasp::sim
