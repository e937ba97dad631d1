// eval --holdout in the library (holdout.hpp): the held-out frames, the per-pixel scoring
// against hand-computed numbers, and fuse / ray-cast / score on the noise-free analytic
// scene of holdout_scene.hpp, clean and with a held-out frame shifted by 1 cm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "holdout_scene.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/holdout.hpp"

using namespace probgrasp;
using namespace probgrasp::eval;

namespace {
fusion::FusionParams sceneFusion(fusion::Variant v) {
  fusion::FusionParams fp;
  fp.variant = v;
  fp.voxel_size_m = 0.004;
  fp.truncation_m = 0.012;
  fp.sensor = "constant";
  return fp;
}
HoldoutParams everyThird() {
  HoldoutParams p;
  p.every_k = 3;
  return p;
}
}  // namespace

TEST(Holdout, HeldOutFramesAreEveryKth) {
  EXPECT_EQ(heldOutFrames(9, 3), (std::vector<size_t>{2, 5, 8}));
  EXPECT_EQ(heldOutFrames(10, 4), (std::vector<size_t>{3, 7}));
  EXPECT_EQ(heldOutFrames(5, 5), (std::vector<size_t>{4}));
  EXPECT_EQ(heldOutFrames(2, 2), (std::vector<size_t>{1}));
  for (int k : {-1, 0, 1}) {
    try {
      heldOutFrames(9, k);
      FAIL() << "K = " << k << " accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("HoldoutParams::every_k"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(heldOutFrames(9, 10), UsageError);
}

TEST(Holdout, ScoresValidMeasuredPixelsOnly) {
  // 4 x 2 images: measured 0 (invalid), NaN, 5.0 (beyond max 3), 0.01 (below min 0.05) do
  // not count; the remaining four measured pixels, three of them predicted.
  DepthImage m(4, 2, 0.f), p(4, 2, 0.f);
  m(1, 0) = std::numeric_limits<float>::quiet_NaN();
  m(2, 0) = 5.0f;
  m(3, 0) = 0.01f;
  m(0, 1) = 1.0f, p(0, 1) = 1.002f;   // |e| = 2 mm
  m(1, 1) = 0.5f, p(1, 1) = 0.499f;   // 1 mm
  m(2, 1) = 0.8f, p(2, 1) = 0.8065f;  // 6.5 mm
  m(3, 1) = 0.7f;                     // not predicted
  p(2, 0) = 5.0f;                     // a prediction where nothing valid was measured
  HoldoutCounts c;
  std::vector<size_t> pixels;
  scoreHeldOutFrame(m, p, 0.05, 3.0, c, &pixels);
  EXPECT_EQ(c.measured, 4u);
  EXPECT_EQ(c.predicted, 3u);
  EXPECT_EQ(pixels, (std::vector<size_t>{4, 5, 6}));
  EXPECT_NEAR(c.coverage(), 0.75, 1e-12);
  EXPECT_NEAR(c.meanAbsError(), (0.002 + 0.001 + 0.0065) / 3, 1e-6);  // float images
  EXPECT_NEAR(c.medianAbsError(), 0.002, 1e-6);
  EXPECT_THROW(scoreHeldOutFrame(m, DepthImage(3, 2, 0.f), 0.05, 3.0, c), UsageError);
}

TEST(Holdout, NoiseFreeSceneIsPredictedWithinAVoxel) {
  const InMemorySequence seq = holdout_test::scene();
  for (auto v : {fusion::Variant::Proposed, fusion::Variant::Traditional}) {
    const HoldoutOutcome o = evaluateHoldout(seq, sceneFusion(v), everyThird());
    SCOPED_TRACE(fusion::variantName(v));
    EXPECT_EQ(o.held_out, (std::vector<size_t>{2, 5, 8}));
    EXPECT_EQ(o.fused_frames, 6u);
    // Every pixel of the scene sees the plane or the sphere: 3 x 64 x 48 measured.
    EXPECT_EQ(o.counts.measured, 3u * 64 * 48);
    EXPECT_GT(o.counts.coverage(), 0.9);
    EXPECT_LT(o.counts.medianAbsError(), 0.004);
    EXPECT_LT(o.counts.meanAbsError(), 0.004);
    ASSERT_EQ(o.sigma_m.size(), o.counts.predicted);
    for (double s : o.sigma_m) ASSERT_TRUE(std::isfinite(s) && s > 0);
    EXPECT_FALSE(o.calibration.empty());
  }
}

TEST(Holdout, OneCentimetreShiftOfAHeldOutFrameGivesOneCentimetre) {
  const auto fp = sceneFusion(fusion::Variant::Proposed);
  const HoldoutOutcome clean = evaluateHoldout(holdout_test::scene(), fp, everyThird());
  // All three held-out frames measured 1 cm too far: the fused frames, hence the volume
  // and every prediction, are the same, and each residual e = z_p - z_m moves by -1 cm.
  const HoldoutOutcome shifted = evaluateHoldout(holdout_test::scene({2, 5, 8}, 0.01), fp, everyThird());
  EXPECT_EQ(shifted.counts.measured, clean.counts.measured);
  EXPECT_EQ(shifted.counts.predicted, clean.counts.predicted);
  EXPECT_NEAR(shifted.counts.meanAbsError(), 0.01, 0.0015);
  EXPECT_NEAR(shifted.counts.medianAbsError(), 0.01, 0.0015);
  // Independently, pixel by pixel: the clean residuals are below 1 cm, so |e - 1 cm| = 1 cm - e.
  // Recompute the signed residuals from the two outcomes' |e| (same pixels, same order).
  ASSERT_EQ(shifted.abs_errors_m.size(), clean.abs_errors_m.size());
  size_t consistent = 0;
  for (size_t i = 0; i < clean.abs_errors_m.size(); ++i) {
    const double a = clean.abs_errors_m[i], b = shifted.abs_errors_m[i];
    // b = |s - 0.01| with |s| = a: b is 0.01 - a or 0.01 + a (the float depth images round
    // at 1e-7 relative, i.e. < 0.1 um here).
    if (std::abs(b - (0.01 - a)) < 2e-6 || std::abs(b - (0.01 + a)) < 2e-6) ++consistent;
  }
  EXPECT_GT(consistent, clean.abs_errors_m.size() * 99 / 100);
  // One corrupted frame of three: a third of the pixels are 1 cm off.
  const HoldoutOutcome one = evaluateHoldout(holdout_test::scene({5}, 0.01), fp, everyThird());
  EXPECT_NEAR(one.counts.meanAbsError(), clean.counts.meanAbsError() + 0.01 / 3, 0.0015);
}

TEST(Holdout, KBeyondTheFramesIsAUsageError) {
  HoldoutParams p;
  p.every_k = 10;
  EXPECT_THROW(evaluateHoldout(holdout_test::scene(), sceneFusion(fusion::Variant::Proposed), p), UsageError);
  p.every_k = 1;
  EXPECT_THROW(evaluateHoldout(holdout_test::scene(), sceneFusion(fusion::Variant::Proposed), p), UsageError);
}
