#include <algorithm>
#include <cctype>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/loop.hpp"

namespace probgrasp::sim {

Policy parsePolicy(const std::string& name, const std::string& field) {
  Policy p;
  p.name = name;
  if (name == "initial-view") {
    p.motion = Motion::InitialView;
  } else if (name == "circular") {
    p.motion = Motion::Circular;
  } else if (name.rfind("forced-", 0) == 0) {
    const std::string n = name.substr(7);
    if (n.empty() || n.size() > 4 ||
        !std::all_of(n.begin(), n.end(), [](unsigned char c) { return std::isdigit(c); }) || std::stoi(n) < 1)
      throwUsageError(field, "forced-N needs a whole number of views N >= 1, got '" + name + "'");
    p.motion = Motion::Circular;
    p.forced_views = std::stoi(n);
  } else if (name == "antipodal-energy" || name == "cluster") {
    // The chapter-2 evaluators inside our loop (the thesis's o.w.vcpd_n analogue).
    p.motion = Motion::NextBestView;
    p.evaluator = grasp::parseEvaluator(name);
  } else if (name == "ours" || name == "ours-se" || name == "ours-rs" || name == "ours-unknown") {
    p.motion = Motion::NextBestView;
    p.gain = name == "ours"      ? explore::GainKind::AverageEntropy
             : name == "ours-se" ? explore::GainKind::SummedEntropy
             : name == "ours-rs" ? explore::GainKind::RearSide
                                 : explore::GainKind::UnknownCount;
  } else {
    throwUsageError(field, "unknown policy '" + name +
                               "' (expected initial-view | circular | forced-N | ours | ours-se | ours-rs | "
                               "ours-unknown | antipodal-energy | cluster)");
  }
  return p;
}

}  // namespace probgrasp::sim
