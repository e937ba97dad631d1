#pragma once
// Why no pose of the best pairs is free by eq 108 (thesis 5.3, THESIS-NOTES note 17): a
// census of the gripper volume points that read <= 0, by where they lie and what the
// volume knows there. A diagnostic of the loop's aborts (the trial line's
// `last_plan.blockers`), not part of the decision.
#include <nlohmann/json.hpp>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/grasp/planner.hpp"

namespace probgrasp::sim {

/// For the `top_pairs` pairs of highest P_fc that pass `gp.pairs.p_threshold`, every pose of
/// the half circle (PoseParams) with the gripper at `opening_m`: the pose with the fewest
/// blocking points per pair, and the blocking points of those poses counted by class:
///   outside              outside the volume's box (PoseParams::outside_is_occupied)
///   unobserved_below_table / unobserved_above_table   W = 0 or unallocated
///   measured_below_table / measured_target / measured_other   W >= gate, mu <= 0
///   low_weight           0 < W < gate and read occupied by the LowWeightRule
/// and by part (finger, palm). `min_weight` is the gate as the planner resolved it
/// (GraspResult::pose_min_weight). `table_z_m`: the support plane (NaN: none).
nlohmann::json explainBlockers(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                               const Eigen::AlignedBox3d& box, const grasp::GripperModel& gripper,
                               const stats::FcLut& lut, const grasp::GraspParams& gp, double min_weight,
                               double opening_m, double table_z_m, int top_pairs = 10);

}  // namespace probgrasp::sim
