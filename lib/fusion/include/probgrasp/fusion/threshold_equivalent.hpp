#pragma once
// The extraction thresholds of the variants in comparable terms. `proposed` and
// `sensor-model` threshold sigma_i = sqrt(1/W_i) with W an inverse variance; the
// count-weighted variants threshold W_i >= W_thr with W a (weighted) measurement count.
// The raw numbers do not compare (the default sigma threshold is a minimum W of about 3
// for proposed but about 20 for sensor-model at 0.5 m / 30 deg with the D435 model), so
// this states each rule as the number of measurements a voxel at the surface needs to be
// extracted, at the reference depth and incidence and head-on.
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::fusion {

struct ThresholdEquivalent {
  std::string rule;       ///< "sigma" (sigma_i < threshold) or "weight" (W_i >= threshold)
  double threshold = 0;   ///< sigma_threshold [normalized] or weight_threshold [1]
  double min_weight = 0;  ///< the W the rule needs: 1 / sigma_thr^2 or W_thr
  double reference_depth_m = 0;
  double reference_incidence_rad = 0;
  /// Measurements a voxel on the surface needs (real-valued, and the integer count that
  /// reaches the threshold) at the reference depth / incidence and head-on (theta = 0) at that depth.
  /// Proposed: per measurement W grows by 1 / (tau^2 + s^2) with tau^2 at its prior
  /// tau0^2 (its expected value while the measurements agree with the sensor model);
  /// sensor-model by 1 / s^2; the count-weighted variants by 1 at the surface.
  double measurements_at_reference = 0;
  int measurements_at_reference_count = 0;
  double measurements_head_on = 0;
  int measurements_head_on_count = 0;

  nlohmann::json toJson() const;
};

/// `p` as resolved (any variant); `noise` is the variant's sensor model.
ThresholdEquivalent thresholdEquivalent(const FusionParams& p, const sensor::NoiseModel& noise);

}  // namespace probgrasp::fusion
