// The next-best-view policies' planner parameters from configs/explore/nbv.yaml, through
// the file reader `probgrasp nbv` uses (io::yamlFileToJson + explore::applyExploreConfig).
#include "probgrasp/io/yaml_json.hpp"
#include "probgrasp/sim/config.hpp"

namespace probgrasp::sim {

explore::PlannerParams loadNbvConfig(const std::string& path, const explore::PlannerParams& defaults) {
  explore::PlannerParams p = defaults;
  Intrinsics sensor = explore::defaultSensorIntrinsics();  // checked, not used: the loop has its camera
  explore::applyExploreConfig(p, sensor, io::yamlFileToJson(path), path);
  return p;
}

}  // namespace probgrasp::sim
