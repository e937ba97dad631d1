// The hand-held camera path of synth:bin (issue 18): speed, rate, aim, determinism, spec keys.
#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "probgrasp/synth/synth.hpp"

using namespace probgrasp;
using namespace probgrasp::synth;

TEST(HandheldPath, MovesAtTheGivenSpeedAndAimsAtTheBin) {
  BinSceneParams p;
  p.handheld = true;
  p.path_speed_mps = 0.8;
  const Eigen::Vector3d look_at(0.01, -0.02, 0.015);
  const auto views = makeHandheldCameraPath(p, look_at);
  ASSERT_EQ(views.size(), 90u);  // 3 s at 30 Hz by default
  double path = 0;
  for (size_t i = 1; i < views.size(); ++i)
    path += (views[i].T_W_C.translation() - views[i - 1].T_W_C.translation()).norm();
  // 3 s at 0.8 m/s, the orbit plus the elevation swing and hand shake: within 15 %.
  const double duration = (views.size() - 1) / p.path_rate_hz;
  EXPECT_NEAR(path / duration, 0.8, 0.12);
  for (const auto& v : views) {
    const Eigen::Vector3d c = v.T_W_C.translation();
    EXPECT_NEAR((c - look_at).norm(), 0.5, 0.006);  // distance +- the shake
    // Optical axis within 1 deg of the look-at point (aim shake 2.6 mm at 0.5 m = 0.3 deg).
    const Eigen::Vector3d axis = v.T_W_C.linear().col(2), to = (look_at - c).normalized();
    EXPECT_GT(axis.dot(to), std::cos(M_PI / 180));
  }
  const auto again = makeHandheldCameraPath(p, look_at);
  EXPECT_EQ(again[45].T_W_C.matrix(), views[45].T_W_C.matrix());  // deterministic
}

TEST(HandheldPath, SpecKeys) {
  const BinSceneParams p = binParamsFromSpec(io::parseDatasetSpec("synth:bin?path=handheld&speed_mps=1.2&views=30"));
  EXPECT_TRUE(p.handheld);
  EXPECT_DOUBLE_EQ(p.path_speed_mps, 1.2);
  EXPECT_EQ(p.viewCount(), 30);
  EXPECT_NE(canonicalBinSpec(p).find("path=handheld"), std::string::npos);
  EXPECT_NE(canonicalBinSpec(p).find("speed_mps=1.2"), std::string::npos);
  // The sphere scenes keep their names.
  const BinSceneParams q = binParamsFromSpec(io::parseDatasetSpec("synth:bin"));
  EXPECT_EQ(canonicalBinSpec(q).find("path="), std::string::npos);
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?path=walk")), UsageError);
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?speed_mps=1")), UsageError);
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?path=handheld&speed_mps=0")), UsageError);
  // poses=none hides the poses at the opener: same scene, same cache entry.
  EXPECT_EQ(canonicalBinSpec(binParamsFromSpec(io::parseDatasetSpec("synth:bin?path=handheld&poses=none"))),
            canonicalBinSpec(binParamsFromSpec(io::parseDatasetSpec("synth:bin?path=handheld"))));
  EXPECT_EQ(cacheEntryName(io::parseDatasetSpec("synth:bin?path=handheld&poses=none")),
            cacheEntryName(io::parseDatasetSpec("synth:bin?path=handheld")));
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?poses=hidden")), UsageError);
}
