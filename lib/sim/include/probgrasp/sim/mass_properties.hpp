#pragma once
// Mass properties of a solid of uniform density bounded by a closed triangle mesh: the
// volume, centre of mass and inertia tensor by the divergence theorem, summed over the
// signed tetrahedra (origin, a, b, c) of the faces. The thesis computed the YCB inertia
// tensors with Meshlab (5.4) instead of the URDFs' placeholder 1e-3 I; this is that step.
#include <Eigen/Core>

#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::sim {

struct MassProperties {
  double volume_m3 = 0;
  double mass_kg = 0;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();     ///< of the uniform solid, mesh frame
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();  ///< about `reference_m`, mesh axes
  Eigen::Vector3d reference_m = Eigen::Vector3d::Zero();    ///< the point the inertia is about
};

/// Uniform solid of total `mass_kg` bounded by `mesh` (outward faces). The inertia is
/// about `reference` when given (parallel-axis shift from the centroid: the URDF's centre
/// of mass), else about the centroid. Throws DataError naming `source` when the volume is
/// not positive (open or inward-facing mesh) or the mass is not positive.
MassProperties meshMassProperties(const TriangleMesh& mesh, double mass_kg, const std::string& source,
                                  const Eigen::Vector3d* reference = nullptr);

}  // namespace probgrasp::sim
