// YAML configs: parsing (yaml-cpp) and the `montecarlo:` section reader with its key and
// type checks: stats::applyMonteCarloConfig + validate.
#include <yaml-cpp/yaml.h>

#include "fuzz_support.hpp"
#include "probgrasp/stats/montecarlo.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text = probgrasp::fuzz::asText(data, size);
  probgrasp::fuzz::rejectOrRead([&] {
    const YAML::Node root = YAML::Load(text);
    probgrasp::stats::MonteCarloParams p;
    probgrasp::stats::applyMonteCarloConfig(root.IsMap() ? root["montecarlo"] : root, "fuzz.yaml", p);
    p.validate();
  });
  return 0;
}
