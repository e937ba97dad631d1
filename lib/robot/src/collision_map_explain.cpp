#include "probgrasp/robot/collision_map_explain.hpp"

#include <algorithm>
#include <string>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::robot {

CollisionMapExplanation explainCollisionMap(const RobotModel& m, const CollisionMap& map, int samples,
                                            std::uint64_t seed) {
  if (samples < 1) throwUsageError("samples", "must be >= 1");
  if (map.size() == 0) throwDataError("collision map", "cells", "the map has no surface cells to explain");
  const CollisionMapParams p = collisionMapParamsOf(map);
  const GridSpec& grid = map.grid();
  CollisionMapExplanation e;
  e.surface_cells = map.size();
  e.limit_margin_rad = p.limit_margin_rad;
  e.samples = samples;
  std::array<std::vector<char>, kMapDims> at_limit;
  for (size_t j = 0; j < kMapDims; ++j) {
    at_limit[j].resize(static_cast<size_t>(grid.counts[j]));
    for (int i = 0; i < grid.counts[j]; ++i) {
      at_limit[j][static_cast<size_t>(i)] =
          nearJointLimit(m.joints[j], grid.lower[j] + i * grid.step, p.limit_margin_rad);
      if (at_limit[j][static_cast<size_t>(i)]) e.limit_layers[j].push_back(i);
    }
  }
  for (size_t c = 0; c < map.size(); ++c) {
    bool any = false;
    for (size_t j = 0; j < kMapDims; ++j)
      if (at_limit[j][static_cast<size_t>(map.cell(c)[j])]) {
        ++e.on_limit_layer_per_joint[j];
        any = true;
      }
    e.on_any_limit_layer += any;
  }
  Rng rng = makeRng(seed, 77);
  for (int s = 0; s < samples; ++s) {
    const size_t c = std::min(map.size() - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(map.size())));
    ++e.reason_counts[invalidityReasons(m, p, map.configuration(c))];
  }
  return e;
}

nlohmann::json CollisionMapExplanation::toJson() const {
  nlohmann::json reasons = nlohmann::json::object();
  for (unsigned r = 0; r <= kAllInvalidReasons; ++r) {
    if (reason_counts[r] == 0 && (r & kTableContact)) continue;  // table combinations only when they occur
    reasons[invalidityReasonName(r)] = static_cast<double>(reason_counts[r]) / samples;
  }
  return {{"surface_cells", surface_cells},
          {"limit_margin_rad", limit_margin_rad},
          {"limit_layers_per_joint", limit_layers},
          {"surface_cells_on_limit_layer_per_joint", on_limit_layer_per_joint},
          {"surface_cells_on_any_limit_layer", on_any_limit_layer},
          {"samples", samples},
          {"sampled_reason_fractions", reasons}};
}

}  // namespace probgrasp::robot
