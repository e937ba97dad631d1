#include "probgrasp/fusion/threshold_equivalent.hpp"

#include <algorithm>
#include <cmath>

namespace probgrasp::fusion {
namespace {

// The integer count that reaches the threshold; the relative slack keeps the default
// rule's "three measurements" (sigma after three equals sigma_thr up to rounding) at 3.
int countReaching(double measurements) {
  if (!std::isfinite(measurements)) return -1;
  return std::max(1, static_cast<int>(std::ceil(measurements * (1 - 1e-12))));
}

}  // namespace

nlohmann::json ThresholdEquivalent::toJson() const {
  return {{"rule", rule},
          {"threshold", threshold},
          {"min_weight", min_weight},
          {"reference_depth_m", reference_depth_m},
          {"reference_incidence_deg", reference_incidence_rad * 180.0 / M_PI},
          {"measurements_at_reference", measurements_at_reference},
          {"measurements_at_reference_count", measurements_at_reference_count},
          {"measurements_head_on", measurements_head_on},
          {"measurements_head_on_count", measurements_head_on_count}};
}

ThresholdEquivalent thresholdEquivalent(const FusionParams& p, const sensor::NoiseModel& noise) {
  ThresholdEquivalent e;
  e.reference_depth_m = p.reference_depth_m;
  e.reference_incidence_rad = p.reference_incidence_rad;
  const bool sigma_rule = p.variant == Variant::Proposed || p.variant == Variant::SensorModel;
  double per_ref = 1, per_head_on = 1;
  if (sigma_rule) {
    e.rule = "sigma";
    e.threshold = resolveSigmaThreshold(p, noise);
    e.min_weight = 1.0 / (e.threshold * e.threshold);
    const double tau_sq = p.variant == Variant::Proposed ? std::max(p.tau0_sq, 0.0) : 0.0;
    const double s_ref = noise.sigma(p.reference_depth_m, p.reference_incidence_rad) / p.truncation_m;
    const double s_0 = noise.sigma(p.reference_depth_m, 0.0) / p.truncation_m;
    per_ref = 1.0 / (tau_sq + s_ref * s_ref);
    per_head_on = 1.0 / (tau_sq + s_0 * s_0);
  } else {
    e.rule = "weight";
    e.threshold = p.weight_threshold;
    e.min_weight = p.weight_threshold;
  }
  e.measurements_at_reference = e.min_weight / per_ref;
  e.measurements_head_on = e.min_weight / per_head_on;
  e.measurements_at_reference_count = countReaching(e.measurements_at_reference);
  e.measurements_head_on_count = countReaching(e.measurements_head_on);
  return e;
}

}  // namespace probgrasp::fusion
