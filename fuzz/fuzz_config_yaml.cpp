// YAML config files outside the fusion / montecarlo sections, through their loaders (key,
// type, range and duplicate-key checks): the depth-noise section (sensor::loadDepthNoiseParams),
// sensor model files (sensor::loadNoiseModel, configs/sensors/*.yaml) and robot files
// (robot::loadRobotModel, configs/robots/*.yaml). The first byte picks the loader.
#include "fuzz_support.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/sensor/depth_noise.hpp"
#include "probgrasp/sensor/noise_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = probgrasp::fuzz::asFile(data + 1, size - 1, ".yaml");
  probgrasp::fuzz::rejectOrRead([&] {
    switch (data[0] % 3) {
      case 0:
        (void)probgrasp::sensor::loadNoiseModel(path);
        break;
      case 1:
        (void)probgrasp::robot::loadRobotModel(path);
        break;
      default:
        (void)probgrasp::sensor::loadDepthNoiseParams(path, "", probgrasp::sensor::DepthNoiseParams{});
    }
  });
  return 0;
}
