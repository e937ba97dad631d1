#pragma once
// The fusion options that `fuse` and `replay` share (--variant, --voxel-size, --truncation,
// --bounds, --sensor, --memory-limit-gb, --refine-poses) and their resolution into FusionParams in the order of
// `fuse`: configs/fusion/<dataset>.yaml, the dataset's sensor, --config's `fusion:`
// section, then the flags. Header-only because tools/CMakeLists.txt compiles cmd_*.cpp
// plus a fixed list; cmd_fuse.cpp can switch to it without a build change.
#include <filesystem>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::cli {

struct FusionCliOptions {
  std::string variant = "proposed";
  std::optional<double> voxel_size, truncation, memory_limit_gb;
  std::string bounds, sensor, refine_poses;
};

/// configs/fusion/<name>.yaml for a dataset: ROBI and synth:bin use Table 3, the
/// simulation / tabletop scenes Table 9.
inline std::string fusionConfigNameFor(const io::DatasetSpec& spec) {
  if (spec.kind == "synth" && spec.path.rfind("tabletop", 0) == 0) return "simulation";
  return "robi";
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
}

/// FusionParams for `seq` (opened from `spec`). Bounds stay empty for "auto" or when
/// neither the config nor --bounds give them.
inline fusion::FusionParams resolveFusionParams(const io::DatasetSpec& spec, const Sequence& seq,
                                                const FusionCliOptions& o, const GlobalOptions& g) {
  namespace fs = std::filesystem;
  fusion::FusionParams p;
  const fs::path cfg = fs::path(configDir()) / "fusion" / (fusionConfigNameFor(spec) + ".yaml");
  if (fs::exists(cfg)) applyFusionYamlFile(p, cfg);
  if (!seq.metadata().sensor.empty()) p.sensor = seq.metadata().sensor;
  if (!g.config_path.empty()) applyFusionYamlFile(p, g.config_path);
  p.variant = fusion::parseVariant(o.variant);
  if (o.voxel_size) p.voxel_size_m = *o.voxel_size;
  if (o.truncation) p.truncation_m = *o.truncation;
  if (o.memory_limit_gb) p.memory_limit_bytes = *o.memory_limit_gb * double(1ull << 30);
  if (!o.sensor.empty()) p.sensor = o.sensor;
  if (!o.refine_poses.empty()) p.refine_poses = fusion::parsePoseRefinement(o.refine_poses, "--refine-poses");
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

}  // namespace probgrasp::cli
