#pragma once
// Scores of the earlier heuristics used as baselines (`--evaluator`):
//   antipodal-energy (2.1.6): pairs from findAntipodalPairs (conditions 1 and 3), condition
//     4 by the pose resolution's gripper-volume check; score eq 13-14 without the GG-CNN
//     term (no learned quality here: w = 0): G_s = 1 / E_g, E_g = kappa ||c_l - c_r|| / 2.
//     Condition 2 (eq 10) holds by construction: the approach is orthogonal to the axis.
//   cluster (2.2.6): eq 19 pair score s, and eq 20 read as
//     q(D) = (1 - exp(-sigma |D|)) * mean_{D} s,
//     where D is the set of antipodal pairs the two finger pads of a resolved grasp cover:
//     both contacts within the pads (|depth along the approach| <= contact_length/2,
//     |offset along the pad's width| <= pad_width/2, on the pad's side of the grasp centre).
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/grasp/pairs.hpp"

namespace probgrasp::grasp {

struct EnergyParams {
  double kappa_n_per_m = 1.0;  ///< spring constant of eq 14 (only scales the score)
};
/// 1 / E_g (eq 13-14, w = 0).
double energyScore(const Contact& l, const Contact& r, const EnergyParams& p);

/// Eq 19: s = (n_l . u_lr + n_r . u_rl) / 2, u_lr = unit(c_l - c_r).
double pairScore(const Contact& l, const Contact& r);

struct ClusterParams {
  double sigma = 0.5;                ///< eq 20 constant [1/pair]
  double contact_length_m = 0.0185;  ///< finger pad length along the approach (window of 2.2.6)
  double pad_width_m = 0.0175;       ///< finger pad width (across the approach and the axis)
};
/// Eq 20 quality of the cluster covered by a grasp with TCP frame T_W_tcp (z = approach,
/// y = closing axis, contacts at +-width/2 along y) among the antipodal `pairs`.
/// Returns q and, through `members`, how many pairs the cluster holds.
double clusterQuality(const std::vector<Contact>& c, const std::vector<ContactPair>& pairs,
                      const Eigen::Isometry3d& T_W_tcp, const ClusterParams& p, size_t* members = nullptr);

}  // namespace probgrasp::grasp
