#pragma once
// The results file of `probgrasp eval` (CLI.md "eval JSON keys") and reading / merging
// several of them (shards) for `probgrasp table`.
//
// File layout:
//   { "kind": "probgrasp-eval-results", "results": [ {per scene x variant}, ... ],
//     "parameters": {...}, "scenes": [...], "shard": "i/n", "probgrasp_version", "seed" }
// Every per-result object holds the CLI.md keys (scene, category, variant,
// point_distance_mm, outliers_pct, completeness_pct, fscore_pct, me_mm, we_mm,
// we_over_me, n_points, n_gt_points, error_vs_sigma, timing with --timing) plus `bin`
// and `counts` (the raw sums from which Total rows are pooled exactly).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/eval/metrics.hpp"

namespace probgrasp::eval {

struct SceneVariantResult {
  std::string scene;     ///< scene name (unique within a results set)
  std::string spec;      ///< dataset spec of the noisy recording
  std::string gt_spec;   ///< dataset spec of the ground-truth recording
  std::string category;  ///< ROBI category or synthetic material class
  std::string bin;       ///< "full" | "low" | "" (unknown)
  std::string variant;
  ReconstructionMetrics reconstruction;       ///< thresholded clouds (Table 4)
  UncertaintyMetrics uncertainty;             ///< unthresholded noisy cloud (Table 5)
  std::vector<ErrorSigmaBin> error_vs_sigma;  ///< Fig 28
  std::vector<PrecisionRecall> tanks_and_temples;
  double tt_voxel_m = 0;
  size_t n_points_unthresholded = 0;
  nlohmann::json timing;             ///< per stage, only with --timing (null otherwise)
  nlohmann::json fusion_parameters;  ///< the variant's resolved FusionParams (null when unknown)
};

nlohmann::json toJson(const SceneVariantResult& r);
/// Reads one per-result object; throws DataError naming `source` and the field.
SceneVariantResult resultFromJson(const nlohmann::json& j, const std::string& source);

/// Loads a results file; throws DataError (file, field) on a missing file, bad JSON,
/// wrong kind or a malformed entry.
std::vector<SceneVariantResult> loadResults(const std::filesystem::path& file);

/// Merges shards: concatenates, drops exact duplicates (same scene and variant with
/// identical metrics), throws DataError for a scene/variant pair that appears twice with
/// different numbers, and sorts by (scene, variant order). `sources` name the inputs.
std::vector<SceneVariantResult> mergeResults(const std::vector<std::vector<SceneVariantResult>>& parts,
                                             const std::vector<std::string>& sources);

/// The order variants appear in tables (CLI.md list), unknown names after, alphabetically.
int variantRank(const std::string& variant);
/// Row order of categories: ROBI categories, then material classes, then the rest.
int categoryRank(const std::string& category);
int binRank(const std::string& bin);

}  // namespace probgrasp::eval
