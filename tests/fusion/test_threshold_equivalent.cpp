// The extraction thresholds as measurement counts (threshold_equivalent.hpp), against
// closed forms and against the update itself.
#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/fusion/threshold_equivalent.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {
FusionParams paramsFor(Variant v) {
  FusionParams p;
  p.variant = v;
  p.truncation_m = 0.006;
  p.tau0_sq = 0.8;
  return p;
}
}  // namespace

TEST(ThresholdEquivalent, DefaultRulesAreThreeMeasurementsAtTheReference) {
  // The default sigma threshold is sqrt(var1 / 3) (note 5): exactly three measurements
  // at the reference depth and incidence, for both sigma variants.
  const auto d435 = sensor::makeNoiseModel("d435");
  for (Variant v : {Variant::Proposed, Variant::SensorModel}) {
    const auto e = thresholdEquivalent(paramsFor(v), *d435);
    EXPECT_EQ(e.rule, "sigma");
    EXPECT_NEAR(e.measurements_at_reference, 3.0, 1e-9);
    EXPECT_EQ(e.measurements_at_reference_count, 3);
  }
  const auto w = thresholdEquivalent(paramsFor(Variant::BylowConst), *d435);
  EXPECT_EQ(w.rule, "weight");
  EXPECT_DOUBLE_EQ(w.min_weight, 3.0);
  EXPECT_EQ(w.measurements_at_reference_count, 3);
  EXPECT_EQ(w.measurements_head_on_count, 3);
}

TEST(ThresholdEquivalent, HeadOnCountsFollowTheClosedForm) {
  // sensor-model: W grows by 1/s^2, so head-on needs 3 s0^2 / s_ref^2 measurements
  // (one, with the D435's angular term); proposed: 3 (tau0^2 + s0^2) / (tau0^2 + s_ref^2).
  const auto d435 = sensor::makeNoiseModel("d435");
  FusionParams p = paramsFor(Variant::SensorModel);
  const double s_ref = d435->sigma(p.reference_depth_m, p.reference_incidence_rad) / p.truncation_m;
  const double s_0 = d435->sigma(p.reference_depth_m, 0.0) / p.truncation_m;
  const auto sm = thresholdEquivalent(p, *d435);
  EXPECT_NEAR(sm.measurements_head_on, 3 * s_0 * s_0 / (s_ref * s_ref), 1e-12);
  EXPECT_NEAR(sm.min_weight, 3 / (s_ref * s_ref), 1e-9);
  EXPECT_EQ(sm.measurements_head_on_count, static_cast<int>(std::ceil(3 * s_0 * s_0 / (s_ref * s_ref))));
  p.variant = Variant::Proposed;
  const auto pr = thresholdEquivalent(p, *d435);
  EXPECT_NEAR(pr.measurements_head_on, 3 * (0.8 + s_0 * s_0) / (0.8 + s_ref * s_ref), 1e-12);
  EXPECT_GT(pr.measurements_head_on_count, sm.measurements_head_on_count);
}

TEST(ThresholdEquivalent, CountMatchesTheUpdateWithTauHeldAtItsPrior) {
  // A given sigma threshold: run the Alg 2 update with v = 0 (tau^2 never moves) and
  // count the measurements until sigma = sqrt(1/W) drops below the threshold.
  sensor::ConstantModel noise(0.002);
  FusionParams p = paramsFor(Variant::Proposed);
  p.sigma_threshold = 0.25;
  const auto e = thresholdEquivalent(p, noise);
  const double s = 0.002 / p.truncation_m;
  auto st = ProbabilisticState<double>::prior(0.8, 0.0);
  int n = 0;
  while (!(std::sqrt(1.0 / st.W) < 0.25) && n < 1000) {
    probabilisticUpdate(st, 0.0, s * s);
    ++n;
  }
  EXPECT_EQ(e.measurements_at_reference_count, n);
  EXPECT_NEAR(e.measurements_at_reference, 16.0 * (0.8 + s * s), 1e-12);
}
