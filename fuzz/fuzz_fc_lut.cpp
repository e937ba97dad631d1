// The force-closure LUT file: stats::FcLut::load.
#include "fuzz_support.hpp"
#include "probgrasp/stats/fc_lut.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string path = probgrasp::fuzz::asFile(data, size, ".bin");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::stats::FcLut::load(path); });
  return 0;
}
