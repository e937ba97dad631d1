// Noise-model values at the reference points of tests/data/golden/noise_models.json
// (computed independently), closed-form values, and config loading.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "repo_data.hpp"

using namespace probgrasp;
using namespace probgrasp::sensor;
namespace fs = std::filesystem;

TEST(NoiseModel, MatchesGoldenReferenceValues) {
  const nlohmann::json j = probgrasp::test_support::goldenJson("noise_models.json");
  AhnD435Model d435;
  NguyenKinectModel kinect;
  ASSERT_GT(j["values"].size(), 10u);
  for (const auto& v : j["values"]) {
    const double z = v["z_m"], theta = v["theta_deg"].get<double>() * M_PI / 180.0;
    EXPECT_NEAR(d435.sigma(z, theta), v["d435_ahn_m"].get<double>(), 1e-12) << z << " " << theta;
    EXPECT_NEAR(kinect.sigma(z, theta), v["kinect_nguyen_m"].get<double>(), 1e-12) << z << " " << theta;
  }
}

TEST(NoiseModel, ClosedFormPoints) {
  AhnD435Model d435;
  EXPECT_NEAR(d435.sigma(1.0, 0.0), 0.001063 + 0.0007278 + 0.003949, 1e-15);
  // theta = pi/4: angular factor (pi/4)/(pi/4)^2 = 4/pi.
  EXPECT_NEAR(d435.sigma(1.0, M_PI / 4) - d435.sigma(1.0, 0.0), 0.022 * 4 / M_PI, 1e-15);
  EnsensoModel ensenso;
  // eq 37 with f = 1083.097 px, b = 0.1011839 m, sigma_d = 0.1 px at z = 0.5 m.
  EXPECT_NEAR(ensenso.sigma(0.5, 0.0), 0.25 * 0.1 / (1083.097 * 0.1011839), 2e-7);
  // Angular term in the same proportion to the head-on sigma at 0.5 m as Ahn's D435 model.
  AhnD435Model d;
  const auto angular = [](const NoiseModel& m) { return m.sigma(0.5, M_PI / 4) - m.sigma(0.5, 0.0); };
  EXPECT_NEAR(angular(ensenso) / ensenso.sigma(0.5, 0.0), angular(d) / d.sigma(0.5, 0.0), 1e-3);
  ConstantModel c(0.002);
  EXPECT_EQ(c.sigma(0.3, 1.2), 0.002);
}

TEST(NoiseModel, IncreasesWithDepthAndAngle) {
  for (const char* name : {"d435", "ensenso", "kinect"}) {
    auto m = makeNoiseModel(name);
    EXPECT_LT(m->sigma(0.5, 0.1), m->sigma(1.0, 0.1)) << name;
    EXPECT_LT(m->sigma(0.8, 0.2), m->sigma(0.8, 1.2)) << name;
    EXPECT_GT(m->sigma(0.8, kMaxIncidenceRad), 10 * m->sigma(0.8, 0.0)) << name;
  }
}

TEST(NoiseModel, ConfigsInRepoMatchBuiltIns) {
  const fs::path dir = fs::path(PROBGRASP_SOURCE_DIR) / "configs";
  for (const char* name : {"d435", "ensenso", "kinect", "constant"}) {
    auto fromFile = resolveNoiseModel(name, dir.string());
    auto builtIn = makeNoiseModel(name);
    EXPECT_EQ(fromFile->name(), builtIn->name());
    for (double z : {0.2, 0.7, 1.2})
      for (double th : {0.0, 0.5, 1.3}) EXPECT_DOUBLE_EQ(fromFile->sigma(z, th), builtIn->sigma(z, th)) << name;
  }
}

TEST(NoiseModel, BadInputs) {
  EXPECT_THROW(makeNoiseModel("lidar"), UsageError);
  const fs::path tmp = fs::path(PROBGRASP_TEST_TMP) / "sensor";
  fs::create_directories(tmp);
  std::ofstream(tmp / "bad.yaml") << "model: [unclosed\n";
  EXPECT_THROW(loadNoiseModel((tmp / "bad.yaml").string()), DataError);
  std::ofstream(tmp / "nomodel.yaml") << "c0_m: 1\n";
  try {
    loadNoiseModel((tmp / "nomodel.yaml").string());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("nomodel.yaml: model"), std::string::npos);
  }
  std::ofstream(tmp / "badnum.yaml") << "model: d435\nc1: abc\n";
  EXPECT_THROW(loadNoiseModel((tmp / "badnum.yaml").string()), DataError);
  EXPECT_THROW(loadNoiseModel((tmp / "missing.yaml").string()), DataError);
}

// Issue 18 part 4: a misspelt key must not fall back silently to the default coefficient.
TEST(NoiseModel, UnknownKeysAreRefusedNamingFileAndKey) {
  const fs::path tmp = fs::path(PROBGRASP_TEST_TMP) / "sensor";
  fs::create_directories(tmp);
  const std::pair<const char*, const char*> cases[] = {
      {"model: d435\nc2_per_metre: 0.004\n", "c2_per_metre"},
      {"model: ensenso\nc1: 0.001\n", "c1"},  // a d435 key the Ensenso model does not have
      {"model: kinect\nmax_incidence: 80\n", "max_incidence"},
      {"model: constant\nsigma: 0.002\n", "sigma"}};
  for (const auto& [text, key] : cases) {
    const fs::path file = tmp / "misspelt.yaml";
    std::ofstream(file) << text;
    try {
      loadNoiseModel(file.string());
      ADD_FAILURE() << text;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("misspelt.yaml: " + std::string(key)), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
    }
  }
}

TEST(NoiseModel, LimitsAreReadWithTheirUnits) {
  const fs::path tmp = fs::path(PROBGRASP_TEST_TMP) / "sensor";
  fs::create_directories(tmp);
  std::ofstream(tmp / "limits.yaml") << "model: constant\nsigma_m: 0.002\nmin_depth_m: 0.2\nmax_depth_m: 6\n"
                                        "max_incidence_deg: 60\n";
  const auto m = loadNoiseModel((tmp / "limits.yaml").string());
  ASSERT_TRUE(m->limits().min_depth_m && m->limits().max_depth_m && m->limits().max_incidence_rad);
  EXPECT_EQ(*m->limits().min_depth_m, 0.2);
  EXPECT_EQ(*m->limits().max_depth_m, 6.0);
  EXPECT_DOUBLE_EQ(*m->limits().max_incidence_rad, M_PI / 3);
  EXPECT_DOUBLE_EQ(m->limits().toJson().at("max_incidence_deg").get<double>(), 60.0);
  EXPECT_FALSE(makeNoiseModel("d435")->limits().max_depth_m.has_value());  // built-ins state none
  for (const char* bad :
       {"max_incidence_deg: 95\n", "max_incidence_deg: 0\n", "min_depth_m: 3\nmax_depth_m: 2\n", "max_depth_m: -1\n"}) {
    std::ofstream(tmp / "badlimits.yaml") << "model: constant\n" << bad;
    EXPECT_THROW(loadNoiseModel((tmp / "badlimits.yaml").string()), DataError) << bad;
  }
  // The repository's configs state the ranges the fusion takes as defaults.
  const std::string dir = std::string(PROBGRASP_SOURCE_DIR) + "/configs";
  EXPECT_EQ(*resolveNoiseModel("d435", dir)->limits().max_depth_m, 10.0);
  EXPECT_EQ(*resolveNoiseModel("ensenso", dir)->limits().max_depth_m, 2.0);
  EXPECT_EQ(*resolveNoiseModel("kinect", dir)->limits().max_depth_m, 4.0);
  EXPECT_DOUBLE_EQ(*resolveNoiseModel("d435", dir)->limits().max_incidence_rad, 85.0 * M_PI / 180.0);
}
