#pragma once
// Table 9's fusion parameters (THESIS-NOTES note 18) as configs/fusion/simulation.yaml holds
// them, read through the library's fusion config reader: the file `probgrasp sim` and the
// tabletop scenes use, so tests and benches cannot drift from it. A missing or bad file
// throws DataError (the test fails).
#include <string>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/io/yaml_json.hpp"

namespace probgrasp::test_support {

inline fusion::FusionParams simulationFusionParams() {
  const std::string path = std::string(PROBGRASP_SOURCE_DIR) + "/configs/fusion/simulation.yaml";
  fusion::FusionParams p;
  fusion::applyFusionConfig(p, io::yamlFileToJson(path).at("fusion"), path);
  return p;
}

}  // namespace probgrasp::test_support
