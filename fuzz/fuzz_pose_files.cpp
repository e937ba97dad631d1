// Timestamped pose and joint files of bag: / dir: datasets (TUM-style `t x y z qx qy qz qw`,
// CSV, joints `t q1 .. qn`): io::readTimedPoses, io::readTimedJoints.
#include "fuzz_support.hpp"
#include "probgrasp/io/bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = probgrasp::fuzz::asFile(data + 1, size - 1, data[0] % 2 ? ".csv" : ".txt");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::io::readTimedPoses(path); });
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::io::readTimedJoints(path); });
  return 0;
}
