#pragma once
// Information gain of a view from its visible voxels V_vis (thesis 4.3.2). One interface
// for four measures; each voxel contributes a value, the view's gain combines the values
// of its visible voxels:
//   average-entropy  eq 67-68: mean of H(v) = 1/2 log(2 pi sigma^2) + 1/2, sigma^2 = 1/W
//   summed-entropy   the sum of H(v) (ours_se)
//   rear-side        Breyer et al. 2022: visible measured voxels with a negative distance,
//                    i.e. behind the observed surface (ours_rs)
//   unknown-count    visible never-observed voxels (the classic frontier count)
// The entropies use the posterior variance of mu under a Gaussian prior of variance
// sigma0^2 (normalized units): sigma^2 = 1 / (W + 1/sigma0^2). A never-observed voxel
// (W = 0) has the prior's variance; for W >> 1/sigma0^2 this is eq 68's 1/W. Why not 1/W
// alone: it is infinite at W = 0, and the D435 model (note 4) gives single grazing
// measurements sigma_t of several xi, i.e. 1/W far above any sensible prior of a value
// bounded to [-1, 1], so "measured once" would otherwise count as more uncertain than
// "never seen" and the average entropy would send the camera back to what it saw.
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

/// Posterior variance 1 / (W + 1/sigma0^2) of a voxel of weight W (W = 0: sigma0^2).
double posteriorVariance(double W, double prior_variance);

/// What one visible voxel contributes: H(v) with the posterior variance for the entropies;
/// 1 or 0 for the counts. Free voxels are never visible (0).
double voxelGainValue(GainKind kind, const fusion::VoxelValue& v, double prior_variance);

/// The view's gain from the sum of its visible voxels' values and their number |V_vis|
/// (eq 67 divides; 0 when nothing is visible).
double combineGain(GainKind kind, double value_sum, int64_t visible_voxels);

/// What H means for this variant (written into the JSON): for proposed and sensor-model
/// 1/W is the estimation variance of mu; for the count-weighted variants W is a sum of
/// per-measurement weights, so the "entropy" is a monotone function of that weight only.
std::string gainMeaning(GainKind kind, fusion::Variant variant);

}  // namespace probgrasp::explore
