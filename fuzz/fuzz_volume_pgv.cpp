// The .pgv volume file: fusion::loadVolume with a 256 MB memory limit (declared sizes above
// it or above the file are refused before allocating).
#include "fuzz_support.hpp"
#include "probgrasp/fusion/volume_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string path = probgrasp::fuzz::asFile(data, size, ".pgv");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::fusion::loadVolume(path, 256.0 * (1 << 20)); });
  return 0;
}
