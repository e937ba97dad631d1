// Per face (a, b, c) the tetrahedron with the origin has signed volume det / 6,
// det = a . (b x c); its first moment det/24 (a + b + c) and its second moment
// (covariance) det/120 (a a^T + b b^T + c c^T + s s^T), s = a + b + c (the canonical
// tetrahedron's covariance mapped linearly). Inertia = trace(C) I - C.
#include "probgrasp/sim/mass_properties.hpp"

#include <cmath>

#include "probgrasp/core/error.hpp"

namespace probgrasp::sim {

MassProperties meshMassProperties(const TriangleMesh& mesh, double mass_kg, const std::string& source,
                                  const Eigen::Vector3d* reference) {
  if (!(mass_kg > 0) || !std::isfinite(mass_kg)) throwDataError(source, "mass", "must be a positive number of kg");
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const double det = a.dot(b.cross(c));
    const Eigen::Vector3d s = a + b + c;
    volume += det / 6.0;
    first += det / 24.0 * s;
    second += det / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(volume > 0)) throwDataError(source, "mesh", "encloses no positive volume (open or inward-facing mesh)");
  MassProperties m;
  m.volume_m3 = volume;
  m.mass_kg = mass_kg;
  m.centroid_m = first / volume;
  const double density = mass_kg / volume;
  // Covariance about the centroid, then about the reference point.
  const Eigen::Matrix3d c_centroid = second - volume * m.centroid_m * m.centroid_m.transpose();
  m.reference_m = reference ? *reference : m.centroid_m;
  const Eigen::Vector3d d = m.reference_m - m.centroid_m;
  const Eigen::Matrix3d c_ref = density * c_centroid + mass_kg * d * d.transpose();
  m.inertia_kg_m2 = c_ref.trace() * Eigen::Matrix3d::Identity() - c_ref;
  return m;
}

}  // namespace probgrasp::sim
