// synth:bin parameters: spec keys, the YAML config and the documented material table.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "probgrasp/synth/synth.hpp"

using namespace probgrasp;
using namespace probgrasp::synth;

TEST(BinParams, SpecKeysAndDefaults) {
  const BinSceneParams d = binParamsFromSpec(io::parseDatasetSpec("synth:bin"));
  EXPECT_EQ(d.fill, Fill::Full);
  EXPECT_EQ(d.material, MaterialClass::Matte);
  EXPECT_EQ(d.seed, 1u);
  EXPECT_EQ(d.viewCount(), 16);
  EXPECT_EQ(d.sensor, "ensenso");
  const Intrinsics k = d.intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 512);
  EXPECT_NEAR(k.fx, 1083.097046 / 2, 1e-9);
  EXPECT_DOUBLE_EQ(k.depth_unit_m, 3.125e-5);

  const BinSceneParams p = binParamsFromSpec(
      io::parseDatasetSpec("synth:bin?fill=low&material=chrome&seed=7&views=5&sensor=d435&gt=1&resolution=full"));
  EXPECT_EQ(p.fill, Fill::Low);
  EXPECT_EQ(p.material, MaterialClass::Chrome);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_EQ(p.viewCount(), 5);
  EXPECT_EQ(p.sensor, "d435");
  EXPECT_EQ(p.intrinsics().width, 1280);
  EXPECT_EQ(binParamsFromSpec(io::parseDatasetSpec("synth:bin?fill=low")).viewCount(), 10);

  for (const char* bad :
       {"synth:bin?fill=half", "synth:bin?material=gold", "synth:bin?seed=x", "synth:bin?views=-1",
        "synth:bin?sensor=lidar", "synth:bin?colour=red", "synth:bin?gt=maybe", "synth:bin?settle=magic"})
    EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec(bad)), UsageError) << bad;
}

TEST(BinParams, CanonicalSpecIgnoresGtAndOrder) {
  const auto a = binParamsFromSpec(io::parseDatasetSpec("synth:bin?seed=2&material=glossy&gt=1"));
  const auto b = binParamsFromSpec(io::parseDatasetSpec("synth:bin?material=glossy&seed=2&fill=full"));
  EXPECT_EQ(canonicalBinSpec(a), canonicalBinSpec(b));
  EXPECT_EQ(cacheEntryName(io::parseDatasetSpec("synth:bin?seed=2&material=glossy&gt=1")),
            cacheEntryName(io::parseDatasetSpec("synth:bin?material=glossy&seed=2")));
  EXPECT_NE(cacheEntryName(io::parseDatasetSpec("synth:bin?seed=2")),
            cacheEntryName(io::parseDatasetSpec("synth:bin?seed=3")));
  EXPECT_EQ(canonicalBinSpec(a).find("gt="), std::string::npos);
}

TEST(BinParams, ConfigFileEqualsCompiledDefaults) {
  const std::string file = std::string(PROBGRASP_SOURCE_DIR) + "/configs/synth/bin.yaml";
  const BinSceneParams from_file = loadBinSceneParams(file, BinSceneParams{});
  // Load over deliberately different values: every key of the file must be present.
  BinSceneParams scrambled;
  scrambled.bin_outer_m *= 2;
  scrambled.parts_full = 1;
  scrambled.views_low = 99;
  scrambled.noise.edges.width_px = 5;
  scrambled.noise.materials[2].tau_rel = 42;
  const BinSceneParams over = loadBinSceneParams(file, scrambled);
  EXPECT_EQ(toJson(from_file), toJson(BinSceneParams{}));
  EXPECT_EQ(toJson(over), toJson(BinSceneParams{}));
}

TEST(BinParams, MaterialNoiseGrowsMatteToChromeAsTable2Ratios) {
  const auto m = BinSceneParams::defaultNoise().materials;
  ASSERT_EQ(m.size(), 4u);
  // Excess over the most diffuse material of the same study, in quadrature (thesis Table 2).
  EXPECT_NEAR(m[1].tau_rel, std::sqrt(3.0 * 3 - 2 * 2) / 2, 1e-3);    // paper vs textiles
  EXPECT_NEAR(m[2].tau_rel, std::sqrt(15.0 * 15 - 8 * 8) / 8, 1e-3);  // plastic vs cement
  EXPECT_NEAR(m[3].tau_rel, std::sqrt(12.0 * 12 - 2 * 2) / 2, 1e-3);  // aluminium vs textiles
  EXPECT_LT(m[1].tau_rel, m[2].tau_rel);
  EXPECT_LT(m[2].tau_rel, m[3].tau_rel);
  EXPECT_LE(m[1].dropout(0.0), m[2].dropout(0.0));
  EXPECT_LT(m[2].dropout(0.0), m[3].dropout(0.0));
}

TEST(BinParams, BadConfigNamesFileAndKey) {
  const std::string dir = PROBGRASP_TEST_TMP;
  std::filesystem::create_directories(dir);
  const std::string f = dir + "/synth_bad.yaml";
  std::ofstream(f) << "bin: {outer_x_m: -1}\n";
  try {
    loadBinSceneParams(f);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("synth_bad.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("bin.outer_x_m"), std::string::npos);
  }
  std::ofstream(f) << "cameras: {elevation_max: 80}\n";
  EXPECT_THROW(loadBinSceneParams(f), DataError);
}

TEST(BinParams, StandardScenesAreTheSixFillMaterialPairs) {
  const auto specs = standardBinScenes();
  ASSERT_EQ(specs.size(), 6u);
  std::set<std::string> canon;
  for (const auto& s : specs) canon.insert(canonicalBinSpec(binParamsFromSpec(io::parseDatasetSpec(s))));
  EXPECT_EQ(canon.size(), 6u);
}
