// Depth PNG reader (16-bit, 8-bit, palette, truncated): io::readDepthPng.
#include "fuzz_support.hpp"
#include "probgrasp/io/depth_png.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string path = probgrasp::fuzz::asFile(data, size, ".png");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::io::readDepthPng(path, 0.001); });
  return 0;
}
