// Sensor model files (configs/sensors/*.yaml): a key that is not a coefficient of the named
// model (a typo, or another model's coefficient) is refused with the file and the key,
// instead of the default coefficient being used silently (issue 19 part 3).
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace {
namespace fs = std::filesystem;

void expectRefused(const std::string& name, const std::string& text, const std::string& field) {
  const fs::path tmp = fs::path(PROBGRASP_TEST_TMP) / "sensor_keys";
  fs::create_directories(tmp);
  const std::string p = (tmp / name).string();
  std::ofstream(p) << text;
  try {
    probgrasp::sensor::loadNoiseModel(p);
    ADD_FAILURE() << "accepted " << text;
  } catch (const probgrasp::DataError& e) {
    EXPECT_NE(std::string(e.what()).find(p + ": " + field + ": unknown key"), std::string::npos) << e.what();
  }
}

TEST(NoiseModelKeys, TheShippedFilesLoad) {
  for (const char* name : {"d435", "ensenso", "kinect", "constant"})
    EXPECT_NO_THROW(
        probgrasp::sensor::loadNoiseModel(std::string(PROBGRASP_SOURCE_DIR) + "/configs/sensors/" + name + ".yaml"))
        << name;
}

TEST(NoiseModelKeys, MisspeltOrForeignCoefficientsAreRefused) {
  expectRefused("typo.yaml", "model: d435\nc0_m: 0.001\nc2_per_mm: 0.004\n", "c2_per_mm");
  // z0_m belongs to the kinect model: with ensenso it would be ignored.
  expectRefused("foreign.yaml", "model: ensenso\nz0_m: 0.4\n", "z0_m");
  expectRefused("constant.yaml", "model: constant\nsigma: 0.002\n", "sigma");
}

}  // namespace
