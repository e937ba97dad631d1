#pragma once
// What `grasp` (and the Python module's plan_grasps / load_volume) read from a volume file
// besides the voxels: the fusion parameters it was fused with, and the target box checked
// against its bounds. Header-only like fuse_options.hpp.
#include <string>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "grasp_options.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::cli {

/// The fusion parameters the volume was fused with, from its metadata. Keys this build does
/// not know (a newer writer) are skipped; a known key with a bad value is an error.
inline fusion::FusionParams fusionParamsOf(const fusion::TsdfVolume& vol, const std::string& path) {
  if (!vol.metadata.contains("parameters") || !vol.metadata["parameters"].is_object())
    throwDataError(path, "metadata.parameters", "missing: write volumes with probgrasp fuse --out-volume");
  fusion::FusionParams fp;
  for (const auto& [key, value] : vol.metadata["parameters"].items()) {
    try {
      fusion::applyFusionConfig(fp, nlohmann::json{{key, value}}, path + ": metadata.parameters");
    } catch (const DataError& e) {
      if (std::string(e.what()).find("unknown fusion parameter") == std::string::npos) throw;
      spdlog::debug("{}: metadata.parameters.{} not used by this build", path, key);
    }
  }
  // The limits' sources last: applying min_depth_m etc. above named this file as their source.
  if (vol.metadata["parameters"].contains("limit_sources"))
    fusion::applyFusionConfig(fp, nlohmann::json{{"limit_sources", vol.metadata["parameters"]["limit_sources"]}},
                              path + ": metadata.parameters");
  return fp;
}

/// `--bbox x0,y0,z0,x1,y1,z1` [m], which must overlap the volume's bounds.
inline Eigen::AlignedBox3d parseTargetBoxIn(const std::string& text, const fusion::TsdfVolume& vol) {
  const Eigen::AlignedBox3d box = parseTargetBox(text);
  if (!box.intersects(vol.box())) throwUsageError("--bbox", "the box does not overlap the volume's bounds");
  return box;
}

}  // namespace probgrasp::cli
