#pragma once
// The fusion options that `fuse` and `replay` share (--variant, --voxel-size, --truncation,
// --bounds, --sensor, --memory-limit-gb, --refine-poses) and their resolution into FusionParams in the order of
// `fuse`: configs/fusion/<dataset>.yaml, the dataset's sensor, --config's `fusion:`
// section, then the flags. Header-only because tools/CMakeLists.txt compiles cmd_*.cpp
// plus a fixed list; cmd_fuse.cpp can switch to it without a build change.
#include <filesystem>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/tracking.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::cli {

struct FusionCliOptions {
  std::string variant = "proposed";
  std::optional<double> voxel_size, truncation, memory_limit_gb;
  std::string bounds, sensor, refine_poses;
  std::string preset, pixel_mask, depth_range;  // issue 18 parts 4-6
};

/// A fusion preset: the defaults per sensor and scale, a file configs/fusion/<file>.yaml.
struct FusionPreset {
  std::string name;    ///< robi | tabletop | d435-handheld
  std::string source;  ///< why this one: "--preset" or what of the dataset chose it
  std::string file;    ///< configs/fusion/... (the file the defaults come from)
};

/// The preset names and their files: ROBI and synth:bin use Table 3 (0.5 mm voxels), the
/// simulation / tabletop scenes Table 9 (3.75 mm), a hand-held D435 recording 5 mm voxels.
inline std::string presetFileName(const std::string& preset) {
  if (preset == "robi") return "robi";
  if (preset == "tabletop") return "simulation";
  if (preset == "d435-handheld") return "d435_handheld";
  throwUsageError("--preset", "expected robi, tabletop or d435-handheld, got '" + preset + "'");
}

/// `--preset` when given, else by the dataset: synth:tabletop -> tabletop; a bag (a
/// RealSense recording: D435 by its depth-units topic, or a bag of unknown sensor) ->
/// d435-handheld; everything else -> robi (Table 3).
inline FusionPreset choosePreset(const io::DatasetSpec& spec, const Sequence& seq, const FusionCliOptions& o) {
  namespace fs = std::filesystem;
  FusionPreset p;
  if (!o.preset.empty()) {
    p.name = o.preset;
    p.source = "--preset";
  } else if (spec.kind == "synth" && spec.path.rfind("tabletop", 0) == 0) {
    p.name = "tabletop";
    p.source = "dataset synth:tabletop";
  } else if (spec.kind == "bag" && (seq.metadata().sensor == "d435" || seq.metadata().sensor.empty())) {
    p.name = "d435-handheld";
    p.source =
        "dataset bag, sensor " + (seq.metadata().sensor.empty() ? std::string("unknown") : seq.metadata().sensor);
  } else {
    p.name = "robi";
    p.source = "dataset " + spec.kind + (seq.metadata().sensor.empty() ? "" : ", sensor " + seq.metadata().sensor);
  }
  p.file = (fs::path(configDir()) / "fusion" / (presetFileName(p.name) + ".yaml")).string();
  return p;
}

inline void applyFusionYamlFile(fusion::FusionParams& p, const std::filesystem::path& file) {
  const YAML::Node root = loadYamlFile(file.string());
  if (root["fusion"]) fusion::applyFusionConfig(p, yamlToJson(root["fusion"]), file.string());
}

inline void addFusionOptions(CLI::App* sub, FusionCliOptions& o, bool with_variant) {
  if (with_variant)
    sub->add_option("--variant", o.variant,
                    "proposed | sensor-model | bylow-exp | bylow-lin | bylow-const | traditional | open3d | "
                    "open3d-scalable")
        ->capture_default_str();
  sub->add_option("--voxel-size", o.voxel_size,
                  "Voxel edge [m], in (0, 1] (default from configs/fusion: 0.0005 ROBI, 0.00375 sim/tabletop)")
      ->check(numberAbove(0, 1));
  sub->add_option("--truncation", o.truncation, "Truncation distance xi [m], in (0, 1] (default from config)")
      ->check(numberAbove(0, 1));
  sub->add_option("--bounds", o.bounds,
                  "Volume box: auto (0.5-99.5 % quantiles of the depth points) or x0,y0,z0,x1,y1,z1 [m] (default: the "
                  "config's, else "
                  "the dataset's suggested workspace as synth:tabletop's Table 9 cube, else auto)");
  sub->add_option(
      "--sensor", o.sensor,
      "Noise model: d435 | ensenso | kinect | constant | FILE.yaml (default: the dataset's sensor, else config)");
  sub->add_option("--memory-limit-gb", o.memory_limit_gb,
                  "Refuse volumes larger than this [GiB], in (0, 1e6] (default 8)")
      ->check(numberAbove(0, 1e6));
  sub->add_option("--refine-poses", o.refine_poses,
                  "none | icp: frame-to-model point-to-plane ICP of each frame's pose against a ray cast of the "
                  "volume so far (thesis 2.2.4); the per-frame correction is reported (default: config, none)")
      ->check(CLI::IsMember({"none", "icp"}));
  sub->add_option("--preset", o.preset,
                  "Fusion defaults per sensor and scale: robi (Table 3: 0.5 mm voxels, 1.5 mm truncation) | tabletop "
                  "(Table 9: 3.75 mm, 11.25 mm) | d435-handheld (5 mm, 15 mm, D435 model) (default: from the dataset: "
                  "bag -> d435-handheld, synth:tabletop -> tabletop, else robi; configs/fusion/*.yaml)")
      ->check(CLI::IsMember({"robi", "tabletop", "d435-handheld"}));
  sub->add_option("--pixel-mask", o.pixel_mask,
                  "own | common: own (the default, today's and the thesis's behaviour) lets each variant cut its own "
                  "pixels (the sensor-model variants also drop pixels without a normal or beyond the max incidence); "
                  "common gives every variant that union of cuts, for like-for-like comparisons (default: config, own)")
      ->check(CLI::IsMember({"own", "common"}));
  sub->add_option("--depth-range", o.depth_range,
                  "MIN,MAX [m]: the depths fused, 0 <= MIN < MAX, finite (default: the config's, else the sensor's "
                  "range from configs/sensors, e.g. D435 0.1-10 m, else 0.05-3 m)");
}

/// --depth-range MIN,MAX [m] (UsageError naming the flag unless 0 <= MIN < MAX, finite).
inline std::pair<double, double> parseDepthRange(const std::string& text) {
  const auto r = parseNumberList(text, "--depth-range", 2);
  if (!(r[0] >= 0)) throwUsageError("--depth-range", "MIN must be >= 0 metres");
  if (!(r[1] > r[0])) throwUsageError("--depth-range", "MAX must exceed MIN");
  return {r[0], r[1]};
}

/// --depth-range into p (the range and its source).
inline void applyDepthRangeFlag(fusion::FusionParams& p, const std::string& text) {
  if (text.empty()) return;
  const auto r = parseDepthRange(text);
  p.min_depth_m = r.first;
  p.max_depth_m = r.second;
  p.limit_sources.min_depth = p.limit_sources.max_depth = "--depth-range";
}

/// FusionParams for `seq` (opened from `spec`): the preset's file (choosePreset), the
/// dataset's sensor, --config, then the flags. The depth range and max incidence stay
/// unset unless one of them gives it (fusion::withSensorLimits then takes the sensor's).
/// Bounds stay empty for "auto" or when neither the config nor --bounds give them.
inline fusion::FusionParams resolveFusionParams(const io::DatasetSpec& spec, const Sequence& seq,
                                                const FusionCliOptions& o, const GlobalOptions& g) {
  namespace fs = std::filesystem;
  fusion::FusionParams p;
  const fs::path cfg = choosePreset(spec, seq, o).file;
  if (fs::exists(cfg)) applyFusionYamlFile(p, cfg);
  if (!seq.metadata().sensor.empty()) p.sensor = seq.metadata().sensor;
  if (!g.config_path.empty()) applyFusionYamlFile(p, g.config_path);
  p.variant = fusion::parseVariant(o.variant);
  if (o.voxel_size) p.voxel_size_m = *o.voxel_size;
  if (o.truncation) p.truncation_m = *o.truncation;
  if (o.memory_limit_gb) p.memory_limit_bytes = *o.memory_limit_gb * double(1ull << 30);
  if (!o.sensor.empty()) p.sensor = o.sensor;
  if (!o.refine_poses.empty()) p.refine_poses = fusion::parsePoseRefinement(o.refine_poses, "--refine-poses");
  if (!o.pixel_mask.empty()) p.pixel_mask = fusion::parsePixelMask(o.pixel_mask, "--pixel-mask");
  applyDepthRangeFlag(p, o.depth_range);
  if (!o.bounds.empty() && o.bounds != "auto") {
    const auto b = parseNumberList(o.bounds, "--bounds", 6);
    const Eigen::Vector3d lo(b[0], b[1], b[2]), hi(b[3], b[4], b[5]);
    if ((hi.array() <= lo.array()).any()) throwUsageError("--bounds", "x1,y1,z1 must exceed x0,y0,z0");
    p.bounds = Eigen::AlignedBox3d(lo, hi);
  } else if (o.bounds == "auto") {
    p.bounds.reset();
  }
  if (!(p.voxel_size_m > 0)) throwUsageError("--voxel-size", "must be > 0 metres");
  if (!(p.truncation_m > 0)) throwUsageError("--truncation", "must be > 0 metres");
  return p;
}

/// Where the bounds come from when neither --bounds nor the config give them: a dataset
/// that suggests a workspace (synth:tabletop: the Table 9 cube, `workspace_bounds_m` in its
/// metadata) gets it, unless --bounds auto asks for the frustum box. Returns the source
/// ("--bounds", "config", "dataset workspace_bounds_m", or "" when still open: auto).
inline std::string applyDatasetWorkspace(fusion::FusionParams& p, const Sequence& seq, const FusionCliOptions& o) {
  if (p.bounds) return o.bounds.empty() ? "config" : "--bounds";
  if (o.bounds == "auto") return "";
  const auto& extra = seq.metadata().extra;
  const auto it = extra.find("workspace_bounds_m");
  if (it == extra.end()) return "";
  const auto b = parseNumberList(it->second, "workspace_bounds_m", 6);
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(b[0], b[1], b[2]), Eigen::Vector3d(b[3], b[4], b[5]));
  return "dataset workspace_bounds_m";
}

/// `--track` of fuse and replay: the parsed mode; a recording without poses fused without
/// tracking gets a warning that points to --track icp (every frame would sit at the identity).
inline fusion::Tracking parseTrackFlag(const std::string& track_flag, const Sequence& seq,
                                       const io::DatasetSpec& spec) {
  const fusion::Tracking track = fusion::parseTracking(track_flag, "--track");
  if (track == fusion::Tracking::None && !fusion::sequenceHasPoses(seq))
    spdlog::warn(
        "{}: the recording has no camera poses, every frame is fused at the identity pose; use --track icp "
        "to estimate them",
        spec.canonical());
  return track;
}

}  // namespace probgrasp::cli
