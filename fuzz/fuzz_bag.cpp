// The bag reader, fed through a file: io::listBagTopics (header, connections, chunks).
#include <rosbag/bag.h>

#include "fuzz_support.hpp"
#include "probgrasp/io/bag.hpp"

// Every rosbag::Bag loads its encryptor plugin through pluginlib and unloads it when the bag
// closes: a dlopen + relocation + dlclose per input, 70 % of the harness's time. One bag
// kept alive holds the plugin library loaded, as it stays in a program that reads many bags.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static rosbag::Bag plugin_holder;
  plugin_holder.setEncryptorPlugin("rosbag/NoEncryptor");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string path = probgrasp::fuzz::asFile(data, size, ".bag");
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::io::listBagTopics(path); });
  return 0;
}
