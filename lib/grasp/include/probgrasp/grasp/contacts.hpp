#pragma once
// Contact candidates on the fused surface (thesis 5.1, eq 91-96, THESIS-NOTES note 15).
//
// A contact is a zero crossing between two N6-adjacent voxels (the same crossings as
// fusion::extractSurface: both measured, sign change, the variant's extraction threshold)
// carrying the TSDF gradient as a Gaussian g ~ N(mu_g, Sigma_g):
//   per voxel, eq 91: mu_g = central differences of mu over the N6 neighbours (normalized
//   distance units, not divided by the spacing: the LUT only needs ||mu_g|| / sigma_m);
//   eq 92: Sigma_g = diag(1/W_p + 1/W_n) per axis;
//   at the crossing, eq 93 with the position weights of eq 54 (note 15: the printed beta of
//   eq 94 is read as the interpolation weight of voxel 1, 1 - s with s = mu1 / (mu1 - mu2)),
//   covariance in the printed (conservative) form b Sigma_1 + (1 - b) Sigma_2.
// A voxel whose N6 neighbour along an axis is not measured uses the one-sided difference
// doubled (so the scale matches the central difference, which spans two voxels) and the
// variance of that doubled difference, 4 (1/W_nb + 1/W_0); with neither neighbour
// measured (unknown, free or outside the grid) the crossing gives no contact
// (rejected_gradient). "Measured" here is W > 0 and mu finite, as in fusion's gradient;
// the extraction threshold applies to the two voxels of the crossing only.
// Cost: the eq 96 mesh is built on a copy of the voxels around the box's crossings only.
//
// Filters, in order, each counted in ContactStats:
//   inside the target box;
//   semi-horizontal (eq 95): angle(up, mu_g) > theta_up (default pi/6);
//   neighbour-consistent (eq 96): max angle to the gradients of the crossings connected to
//   it by a marching-cubes triangle (fusion::extractMesh's triangulation, vtkFlyingEdges3D)
//   <= theta_n (default pi/6). A crossing without any mesh neighbour is rejected (it is
//   isolated: nothing verifies it). Neighbours are taken among all crossings in the box
//   that have a gradient, before the semi-horizontal filter.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::grasp {

struct Contact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< world [m] (eq 54)
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();      ///< E[g] (eq 93), points out of the object (towards mu > 0)
  Eigen::Vector3d gradient_var = Eigen::Vector3d::Zero();  ///< diagonal of Sigma_g (eq 92-93), normalized units^2
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();        ///< gradient / ||gradient|| (unit)
  Eigen::Vector3i voxel = Eigen::Vector3i::Zero();         ///< lower voxel of the crossing edge
  int axis = 0;                                            ///< edge direction 0 = x, 1 = y, 2 = z
  double sigma_p = 0;                                      ///< sqrt(1 / min(W1, W2)) (note 5)
};

struct ContactParams {
  double theta_up_rad = 0.52359877559829887;      ///< eq 95, pi/6
  double theta_n_rad = 0.52359877559829887;       ///< eq 96, pi/6
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< world up (unit)
  bool semi_horizontal = true;                    ///< apply eq 95
  bool neighbour_consistency = true;              ///< apply eq 96
  bool apply_threshold = true;                    ///< the variant's extraction threshold (note 5/6)
  /// Eq 96 neighbours from a mesh built by fusion::extractMesh and matched back to the
  /// crossings (the reference, for tests) instead of from the marching-cubes case table
  /// directly (default; the same pairs, several times faster).
  bool neighbours_from_mesh = false;
};

struct ContactStats {
  size_t crossings = 0;            ///< zero crossings inside the box
  size_t rejected_up = 0;          ///< eq 95
  size_t rejected_neighbours = 0;  ///< eq 96 (including isolated crossings)
  size_t rejected_gradient = 0;    ///< no usable gradient
  size_t kept = 0;
  nlohmann::json toJson() const;
};

struct ContactSet {
  std::vector<Contact> contacts;  ///< canonical order (as fusion::extractSurface), deterministic
  ContactStats stats;
};

/// Contacts inside `box` (world [m]). Deterministic for any thread count.
ContactSet extractContacts(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                           const Eigen::AlignedBox3d& box, const ContactParams& p);

}  // namespace probgrasp::grasp
