#pragma once
// Synthetic datasets generated on the fly (`synth:NAME?...`), deterministic by seed, and
// cached on disk by their canonical spec in ROBI layout ($PROBGRASP_CACHE_DIR, default
// ~/.cache/probgrasp/synth). The embedded default is `synth:bin`; `synth:tabletop` is the
// grasping scene (tabletop_scene.hpp).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::synth {

/// Registers the `synth` kind with io::openDataset (call once at start-up; idempotent).
void registerDatasetKind();

/// `dataset synth NAME --out DIR`: writes the dataset named by `spec` (e.g. "bin?fill=low&seed=3",
/// kind optional) into DIR in ROBI layout, atomically. Returns a JSON summary (scenes,
/// frames, objects, parameters).
nlohmann::json writeSynthDataset(const io::DatasetSpec& spec, const std::filesystem::path& out, bool overwrite);

/// The standard set of scenes `eval` uses when no spec is given: full and low bin for each
/// of the three material classes (6 specs, seed 1).
std::vector<std::string> standardBinScenes();

/// The cache folder: $PROBGRASP_CACHE_DIR/synth, default ~/.cache/probgrasp/synth.
std::filesystem::path cacheRoot();

/// Cache entry folder name of a `synth:bin` (bin_...) or `synth:tabletop` (tabletop_...)
/// spec: readable parameters plus a hash of the canonical spec (without gt), the
/// generator version, the config file's contents and, for a YCB target, its files.
std::string cacheEntryName(const io::DatasetSpec& spec);

struct CachedScene {
  std::filesystem::path root;        ///< ROBI root of the entry (cacheRoot()/cacheEntryName())
  std::filesystem::path scene_path;  ///< root/OBJECT/Scene_N
  std::string sensor_folder;         ///< Ensenso | RealSense | ...
  bool generated = false;            ///< written by this call (false: reused)
};

/// Generates the scene into the cache unless present (atomic: staging folder + rename,
/// serialised by a lock file so that concurrent processes generate it once).
CachedScene ensureCachedBinScene(const io::DatasetSpec& spec);
/// The same for `synth:tabletop?...` (root/Tabletop/Scene_1; root/synth.json holds the
/// target's bbox and the suggested workspace box).
CachedScene ensureCachedTabletopScene(const io::DatasetSpec& spec);

/// Opens `synth:bin?...` or `synth:tabletop?...` (generating it on first use); gt=1 opens
/// the sprayed (bin) or noise-free (tabletop) ground-truth recording. Tabletop metadata
/// extras: target_bbox_m and workspace_bounds_m as "x0,y0,z0,x1,y1,z1" [m].
std::unique_ptr<Sequence> openSynth(const io::DatasetSpec& spec);

}  // namespace probgrasp::synth
