// Eq 67-68 and the count gains of issue 16 (rear-side: Breyer et al. 2022).
#include "probgrasp/explore/gain.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/core/error.hpp"

namespace probgrasp::explore {
namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
}

GainKind parseGainKind(const std::string& name, const std::string& option) {
  if (name == "average-entropy") return GainKind::AverageEntropy;
  if (name == "summed-entropy") return GainKind::SummedEntropy;
  if (name == "rear-side") return GainKind::RearSide;
  if (name == "unknown-count") return GainKind::UnknownCount;
  throwUsageError(option, "'" + name + "' is not one of average-entropy, summed-entropy, rear-side, unknown-count");
}

std::string gainName(GainKind kind) {
  switch (kind) {
    case GainKind::AverageEntropy:
      return "average-entropy";
    case GainKind::SummedEntropy:
      return "summed-entropy";
    case GainKind::RearSide:
      return "rear-side";
    case GainKind::UnknownCount:
      return "unknown-count";
  }
  return "";
}

bool isEntropyGain(GainKind kind) { return kind == GainKind::AverageEntropy || kind == GainKind::SummedEntropy; }

double gaussianEntropy(double variance) { return 0.5 * std::log(kTwoPi * variance) + 0.5; }  // eq 68

double posteriorVariance(double W, double prior_variance) { return 1.0 / (std::max(W, 0.0) + 1.0 / prior_variance); }

double voxelGainValue(GainKind kind, const fusion::VoxelValue& v, double prior_variance) {
  const fusion::VoxelState s = v.state();
  if (s == fusion::VoxelState::Free) return 0.0;
  switch (kind) {
    case GainKind::AverageEntropy:
    case GainKind::SummedEntropy:
      return gaussianEntropy(posteriorVariance(s == fusion::VoxelState::Unknown ? 0.0 : v.W, prior_variance));  // eq 68
    case GainKind::RearSide:
      return s == fusion::VoxelState::Measured && v.mu < 0 ? 1.0 : 0.0;
    case GainKind::UnknownCount:
      return s == fusion::VoxelState::Unknown ? 1.0 : 0.0;
  }
  return 0.0;
}

double combineGain(GainKind kind, double value_sum, int64_t visible_voxels) {
  if (kind == GainKind::AverageEntropy) return visible_voxels > 0 ? value_sum / double(visible_voxels) : 0.0;  // eq 67
  return value_sum;
}

std::string gainMeaning(GainKind kind, fusion::Variant variant) {
  switch (kind) {
    case GainKind::RearSide:
      return "number of visible measured voxels with mu < 0 (behind the observed surface; Breyer et al. 2022)";
    case GainKind::UnknownCount:
      return "number of visible voxels never observed (W = 0)";
    default:
      break;
  }
  const std::string what =
      kind == GainKind::AverageEntropy ? "mean over the visible voxels of " : "sum over the visible voxels of ";
  if (variant == fusion::Variant::Proposed || variant == fusion::Variant::SensorModel)
    return what +
           "H = 1/2 log(2 pi sigma^2) + 1/2 with sigma^2 = 1/(W + 1/sigma0^2) the posterior variance of mu "
           "(eq 67-68: 1/W is its estimation variance; sigma0^2 the prior_variance, never observed voxels have it)";
  return what +
         "H = 1/2 log(2 pi / (W + 1/sigma0^2)) + 1/2 with W this variant's accumulated measurement weight (a "
         "count, no variance meaning: H only falls as measurements accumulate; never observed voxels have sigma0^2, "
         "the prior_variance)";
}

}  // namespace probgrasp::explore
