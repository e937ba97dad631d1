#pragma once
// Camera poses that look at a point: the optical axis +z_C from `eye` towards `target`,
// OpenCV image axes (x right, y down), as T_W_C. One body for the synthetic view spheres
// (lib/synth), the simulation's camera (lib/sim) and the tests' views.
#include <Eigen/Geometry>

#include "probgrasp/core/transform.hpp"

namespace probgrasp {

/// z = (target - eye) normalised, x = `x_axis` (the caller's unit image x-axis,
/// perpendicular to z), y = (z x x) normalised; translation = eye.
Transform lookAtWithXAxis(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& x_axis);

/// The image x-axis horizontal: x = (z x e_z) normalised, so image "up" points towards world
/// +z; straight above or below the target (|z x e_z| < 1e-6) x = world e_x.
Transform lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// The horizontal x-axis for a camera at azimuth `phi` (position direction (cos phi, sin phi, .)
/// around the target): d/dphi of it, (-sin phi, cos phi, 0), also defined straight above.
Eigen::Vector3d azimuthXAxis(double phi_rad);

}  // namespace probgrasp
