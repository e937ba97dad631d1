// The collision-map file (JSON header line + int8 cells): robot::loadCollisionMap.
#include "fuzz_support.hpp"
#include "probgrasp/robot/collision_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string path = probgrasp::fuzz::asFile(data, size, ".pgcmap");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::robot::loadCollisionMap(path); });
  return 0;
}
