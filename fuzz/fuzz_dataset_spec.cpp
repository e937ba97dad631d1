// Dataset spec strings KIND:PATH?k=v&...: io::parseDatasetSpec and the typed getters.
#include "fuzz_support.hpp"
#include "probgrasp/io/dataset_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text = probgrasp::fuzz::asText(data, size);
  probgrasp::fuzz::rejectOrRead([&] {
    const auto spec = probgrasp::io::parseDatasetSpec(text);
    (void)spec.canonical();
    for (const char* key : {"gt", "scene", "frames", "seed", "depth_unit_m"}) {
      probgrasp::fuzz::rejectOrRead([&] { (void)spec.getBool(key, false); });
      probgrasp::fuzz::rejectOrRead([&] { (void)spec.getDouble(key, 0.0); });
      probgrasp::fuzz::rejectOrRead([&] { (void)spec.getInt(key, 0); });
    }
  });
  return 0;
}
