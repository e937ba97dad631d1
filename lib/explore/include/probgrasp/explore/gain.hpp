#pragma once
// Information gain of a view from its visible voxels V_vis (thesis 4.3.2). One interface
// for four measures; each voxel contributes a value, the view's gain combines the values
// of its visible voxels:
//   average-entropy  eq 67-68: mean of H(v) = 1/2 log(2 pi sigma^2) + 1/2, sigma^2 = 1/W
//   summed-entropy   the sum of H(v) (ours_se)
//   rear-side        Breyer et al. 2022: visible measured voxels with a negative distance,
//                    i.e. behind the observed surface (ours_rs)
//   unknown-count    visible never-observed voxels (the classic frontier count)
// Never-observed voxels (W = 0) enter the entropies with the prior's variance.
#include <cstdint>
#include <string>

#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::explore {

enum class GainKind { AverageEntropy, SummedEntropy, RearSide, UnknownCount };

/// "average-entropy" | "summed-entropy" | "rear-side" | "unknown-count"; UsageError naming
/// `option` otherwise.
GainKind parseGainKind(const std::string& name, const std::string& option = "gain");
std::string gainName(GainKind kind);
bool isEntropyGain(GainKind kind);

/// Eq 68 for a Gaussian of this variance [nats].
double gaussianEntropy(double variance);

/// The variance a never-observed voxel's mu is given (normalized units): the variance
/// after the weakest single measurement inside the band (sigma_t = 1, i.e. sigma_z = xi),
/// so that every voxel measured once is at least as certain as an unknown one:
/// 1 + max(tau0^2, 0) for proposed (Alg 2: 1/W = sigma_t^2 + tau0^2), 1 for the other
/// variants (sensor-model: 1/W = sigma_t^2; count-weighted: one count, W = 1).
double defaultUnknownVariance(const fusion::FusionParams& fp);

/// What one visible voxel contributes: H(v) with sigma^2 = 1/W (unknown_variance when
/// W = 0) for the entropies; 1 or 0 for the counts. Free voxels are never visible (0).
double voxelGainValue(GainKind kind, const fusion::VoxelValue& v, double unknown_variance);

/// The view's gain from the sum of its visible voxels' values and their number |V_vis|
/// (eq 67 divides; 0 when nothing is visible).
double combineGain(GainKind kind, double value_sum, int64_t visible_voxels);

/// What H means for this variant (written into the JSON): for proposed and sensor-model
/// 1/W is the estimation variance of mu; for the count-weighted variants W is a sum of
/// per-measurement weights, so the "entropy" is a monotone function of that weight only.
std::string gainMeaning(GainKind kind, fusion::Variant variant);

}  // namespace probgrasp::explore
