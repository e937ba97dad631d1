#pragma once
// The fusion parameters a volume file was fused with, from its metadata (grasp, nbv).
// Header-only like fuse_options.hpp (tools/CMakeLists.txt compiles cmd_*.cpp).
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::cli {

/// Keys this build does not know (a newer writer) are skipped; a known key with a bad
/// value is an error naming `path`.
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
  return fp;
}

}  // namespace probgrasp::cli
