#pragma once
// The evaluation protocol of thesis 3.3.1 over datasets (`probgrasp eval`):
// per scene and variant, fuse the noisy recording and the ground-truth ("sprayed")
// recording with the same variant and settings, keep only the points within
// object_distance_m (1 cm) of a ground-truth object mesh at its ground-truth pose (in
// both clouds), and compare the noisy reconstruction with that variant's own
// ground-truth reconstruction:
//  * Table 4 metrics (metrics.hpp) on the thresholded clouds S^ (noisy) and S (GT);
//  * ME / WE and the Fig 28 curve on the noisy cloud extracted WITHOUT thresholds
//    (apply_threshold = false: sigma_thr = inf, W_thr = 0; note 7), each point's error
//    being its distance to the nearest point of the GT reconstruction extracted without
//    thresholds too. (Against the thresholded S the reference would differ per variant:
//    each variant's threshold thins its own S differently, and a noisy point over a gap
//    in S measures the distance to the next surface, which made the strictest threshold
//    look like the worst fusion; eval/README.md has the numbers.);
//  * Tanks-and-Temples precision / recall / F of S^ against S after voxel-grid
//    downsampling both to a common spacing.
// The fused volume is restricted to the objects' bounding box grown by the object
// distance, the truncation and two voxels (unless the fusion settings give bounds): the
// projective update is per voxel, so every voxel that can produce a point within the
// object distance gets the same values as in a volume over the whole scene.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/eval/metrics.hpp"
#include "probgrasp/eval/results.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::eval {

/// One scene to evaluate.
struct EvalScene {
  std::string name;                                  ///< unique label; empty = derived from the dataset (metadata name)
  std::string spec;                                  ///< dataset spec of the noisy recording
  std::string gt_spec;                               ///< ground-truth recording; empty = `spec` with gt=1 added
  std::string category;                              ///< empty = the dataset's metadata category ("unknown" if none)
  std::string bin;                                   ///< "full" | "low"; empty = metadata extra "fill" or spec key fill
  nlohmann::json fusion = nlohmann::json::object();  ///< FusionParams keys for this scene (fusion::applyFusionConfig)
};

struct EvalParams {
  std::vector<fusion::Variant> variants;  ///< empty = fusion::allVariants()
  /// FusionParams keys applied to every scene after the scene's own (command line, --config).
  nlohmann::json fusion = nlohmann::json::object();
  double inlier_threshold_m = 0.002;  ///< Table 3: 2 mm
  double object_distance_m = 0.01;    ///< Table 3: 1 cm
  std::vector<double> tt_thresholds_m = {0.0005, 0.001, 0.002};
  double tt_voxel_m = 0;                 ///< common spacing for T&T; 0 = 2 x voxel size
  ErrorSigmaParams error_sigma;          ///< Fig 28: 16 bins, 5 % trimmed each side
  int jobs = 1;                          ///< scenes evaluated in parallel
  int shard_index = 1, shard_count = 1;  ///< evaluate scenes k with k % count == index - 1
  std::string export_ply_dir;            ///< write coloured PLY clouds here when not empty
  std::string config_dir;                ///< configs/ (noise models by name)
  bool timing = false;                   ///< per-result "timing" objects
  nlohmann::json toJson() const;
};

/// Parses "i/n" (1 <= i <= n); throws UsageError naming the field `shard`.
void parseShard(const std::string& text, int& index, int& count);
/// The scenes of shard index/count (deterministic: by position in the list).
std::vector<EvalScene> selectShard(const std::vector<EvalScene>& scenes, int index, int count);

/// `spec` with gt=1 added (UsageError if it already selects a ground-truth recording).
std::string groundTruthSpec(const std::string& spec);

/// The embedded default: synth::standardBinScenes() (full and low bin for matte, glossy,
/// chrome) with the fusion settings of configs/eval/synth_bin.yaml when present.
/// Throws UsageError when this build has no lib/synth. Declared after SceneList.
struct SceneList;
SceneList standardScenes(const std::string& config_dir);

/// A scene list file (eval/robi.yaml layout, see eval/README.md).
struct SceneList {
  std::vector<EvalScene> scenes;
  nlohmann::json fusion = nlohmann::json::object();  ///< `fusion`: FusionParams keys for every scene
  std::optional<double> inlier_threshold_m;          ///< `metrics.inlier_threshold_m`
  std::optional<double> object_distance_m;           ///< `metrics.object_distance_m`
};

/// Reads a scene list: `root` (dataset root, relative to the file or absolute;
/// `root_override` wins when not empty), `sensor` (ROBI sensor folder, default Ensenso),
/// `noisy_views` (all | gt_subset: fuse only the noisy views that have a GT view),
/// `fusion`, `metrics`, `categories` (object -> category) and `scenes` (each `object`,
/// `scene` number, `bin`, optional `category` and `fusion`). Every scene becomes
/// robi:ROOT/OBJECT/Scene_N?sensor=S (ground truth: the same with gt=1); the file may
/// also give `spec` / `gt_spec` directly. The file's `fusion` keys are merged into each
/// scene's. Only scenes with a ground-truth recording belong there. Throws DataError
/// naming file and key; a file without `scenes` gives an empty list.
SceneList loadSceneList(const std::string& yaml_path, const std::string& root_override = "");

/// Progress callback: called after each scene x variant (thread-safe calls).
using EvalProgress = std::function<void()>;

/// Evaluates one scene for every variant (in params.variants order).
std::vector<SceneVariantResult> evaluateScene(const EvalScene& scene, const EvalParams& params,
                                              StageTimer* timer = nullptr, const EvalProgress& progress = {});

/// Evaluates the shard of `scenes` with params.jobs workers and returns the results file
/// JSON (kind, results in scene-list order then variant order, scenes, parameters,
/// shard). Deterministic for any jobs / thread count. The caller adds version and seed.
nlohmann::json runEvaluation(const std::vector<EvalScene>& scenes, const EvalParams& params,
                             StageTimer* timer = nullptr, const EvalProgress& progress = {});

/// The results of a results JSON (as written by runEvaluation).
std::vector<SceneVariantResult> resultsFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace probgrasp::eval
