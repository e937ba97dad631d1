#pragma once
// Why a collision map's surface cells are invalid (`robot collision-map explain`): the
// exact count of cells on a joint-limit grid layer, and the InvalidReason breakdown of a
// seeded random sample of cells, re-evaluated with the map's own build parameters.
#include <array>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {

struct CollisionMapExplanation {
  size_t surface_cells = 0;
  double limit_margin_rad = 0;
  /// Per joint, the grid indices within the margin of a limit (nearJointLimit): cells on
  /// such a layer are invalid whatever the arm's geometry.
  std::array<std::vector<int>, kMapDims> limit_layers;
  std::array<size_t, kMapDims> on_limit_layer_per_joint{};  ///< surface cells on a layer of joint j
  size_t on_any_limit_layer = 0;
  int samples = 0;
  std::array<int, kAllInvalidReasons + 1> reason_counts{};  ///< sampled cells per invalidityReasons value
  /// {"surface_cells", "limit_margin_rad", "limit_layers_per_joint",
  ///  "surface_cells_on_limit_layer_per_joint", "surface_cells_on_any_limit_layer", "samples",
  ///  "sampled_reason_fractions": {"valid" | "limit+manipulability" | ...: fraction}}
  /// (table combinations listed only when they occur).
  nlohmann::json toJson() const;
};

/// samples >= 1 cells drawn uniformly (seeded) from a non-empty map.
CollisionMapExplanation explainCollisionMap(const RobotModel& m, const CollisionMap& map, int samples,
                                            std::uint64_t seed);

}  // namespace probgrasp::robot
