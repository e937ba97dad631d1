// The bag reader, fed through a file: io::listBagTopics (header, connections, chunks).
#include "fuzz_support.hpp"
#include "probgrasp/io/bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string path = probgrasp::fuzz::asFile(data, size, ".bag");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::io::listBagTopics(path); });
  return 0;
}
