// Names of the grasp evaluators (`--evaluator`).
#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/planner.hpp"

namespace probgrasp::grasp {

Evaluator parseEvaluator(const std::string& s) {
  if (s == "probabilistic") return Evaluator::Probabilistic;
  if (s == "antipodal-energy") return Evaluator::AntipodalEnergy;
  if (s == "cluster") return Evaluator::Cluster;
  throwUsageError("evaluator", "unknown evaluator '" + s + "' (probabilistic, antipodal-energy, cluster)");
}

std::string evaluatorName(Evaluator e) {
  switch (e) {
    case Evaluator::Probabilistic:
      return "probabilistic";
    case Evaluator::AntipodalEnergy:
      return "antipodal-energy";
    case Evaluator::Cluster:
      return "cluster";
  }
  return "probabilistic";
}

}  // namespace probgrasp::grasp
