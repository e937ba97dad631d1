#pragma once
// Evaluation without ground truth (`probgrasp eval --holdout K`, issue 18 part 3): per
// scene and variant, fuse every frame but every K-th (frames K-1, 2K-1, ... 0-based are
// held out), ray-cast the fused volume (fusion::raycast) from each held-out frame's pose
// with the dataset's intrinsics, and score the prediction against that frame's measured
// depth (holdout_table.hpp: median / mean |z_p - z_m|, coverage of measured pixels).
//
// Sigma calibration (the Fig 28 idea without ground truth): a hit's predicted sigma is the
// extraction's sigma_p = sqrt(1 / min(W1, W2)) (eq 53-54, note 5) of the nearest point of
// the unthresholded surface (ExtractionParams::apply_threshold = false), times the
// truncation xi, in metres; the curve is errorVersusSigma (metrics.hpp) of |e| over those
// sigmas. For proposed / sensor-model W is an inverse variance, so sigma is the predicted
// standard deviation of the fused surface; for the count-weighted variants it is the
// same formula on counts (as in Table 5). The held-out frame's own noise adds to |e|, so a
// calibrated sigma is a lower bound of the residual, not equal to it.
//
// The fused volume's bounds are the fusion settings' or fusion::autoBounds of the fused
// frames; the ray cast covers the fusion's depth range [min_depth_m, max_depth_m], and a
// measured pixel is valid when its depth is finite and inside that range.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/core/image.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/eval/holdout_table.hpp"
#include "probgrasp/eval/metrics.hpp"
#include "probgrasp/eval/pipeline.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::eval {

struct HoldoutParams {
  int every_k = 0;                                   ///< hold out every K-th frame; 2 <= K <= frames
  std::vector<fusion::Variant> variants;             ///< empty = fusion::allVariants()
  nlohmann::json fusion = nlohmann::json::object();  ///< FusionParams keys after the scene's own
  ErrorSigmaParams error_sigma;                      ///< calibration curve bins
  double raycast_step_voxels = 0.5;                  ///< fusion::RaycastParams::step_voxels
  int jobs = 1;                                      ///< scenes in parallel
  int shard_index = 1, shard_count = 1;
  std::string config_dir;  ///< configs/ (noise models by name)
  bool timing = false;
  nlohmann::json toJson() const;
};

/// The held-out frame indices (K-1, 2K-1, ... < frames). UsageError naming
/// HoldoutParams::every_k when K < 2 or K > frames.
std::vector<size_t> heldOutFrames(size_t frames, int every_k);

/// Adds one held-out frame: every measured pixel with a finite depth in [min_depth_m,
/// max_depth_m] counts as measured; where `predicted` > 0 too, |predicted - measured| is
/// added. `pixels` (optional) receives the linear indices (v * width + u) of the
/// predicted pixels in that order. Images must have the same size (UsageError otherwise).
void scoreHeldOutFrame(const DepthImage& measured, const DepthImage& predicted, double min_depth_m, double max_depth_m,
                       HoldoutCounts& counts, std::vector<size_t>* pixels = nullptr);

struct HoldoutOutcome {
  HoldoutCounts counts;
  std::vector<double> abs_errors_m;        ///< per predicted pixel, frames in order
  std::vector<double> sigma_m;             ///< the predicted sigma of each of those pixels [m]
  std::vector<ErrorSigmaBin> calibration;  ///< errorVersusSigma(abs_errors_m, sigma_m)
  std::vector<size_t> held_out;            ///< frame indices
  size_t fused_frames = 0;
  nlohmann::json fusion_parameters;  ///< the resolved FusionParams
};

/// One sequence and one variant (fp.variant): fuse all frames but the held-out ones,
/// ray-cast, score. Noise model from fp.sensor (params.config_dir).
HoldoutOutcome evaluateHoldout(const Sequence& seq, const fusion::FusionParams& fp, const HoldoutParams& params,
                               StageTimer* timer = nullptr);

/// The shard of `scenes` (EvalScene: spec, name, category, bin, fusion; gt_spec unused),
/// every variant, params.jobs scenes in parallel: the holdout results file JSON (kind
/// kHoldoutResultsKind, results in scene order then variant order, scenes, parameters,
/// shard). Deterministic for any jobs / thread count. The caller adds version and seed.
nlohmann::json runHoldout(const std::vector<EvalScene>& scenes, const HoldoutParams& params,
                          StageTimer* timer = nullptr, const EvalProgress& progress = {});

}  // namespace probgrasp::eval
