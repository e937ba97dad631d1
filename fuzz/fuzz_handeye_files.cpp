// Hand-eye inputs: pose files (YAML map / 4x4 / 7 or 6 numbers) and camera intrinsics YAML:
// calib::readPoseFile, calib::readCameraIntrinsics. The first byte picks the reader.
#include "fuzz_support.hpp"
#include "probgrasp/calib/calib_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool pose = data[0] % 2 == 0;
  const std::string path = probgrasp::fuzz::asFile(data + 1, size - 1, pose ? ".txt" : ".yaml");
  probgrasp::fuzz::rejectOrRead([&] {
    if (pose)
      probgrasp::calib::readPoseFile(path);
    else
      probgrasp::calib::readCameraIntrinsics(path);
  });
  return 0;
}
