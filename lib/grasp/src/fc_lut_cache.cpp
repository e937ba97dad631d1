// The force-closure table for grasping, built once per parameter set and cached on disk
// ($PROBGRASP_CACHE_DIR/fc_lut/<hash of FcLutParams>.bin, default ~/.cache/probgrasp):
// building the default 90 x 200 x 1e5 table takes seconds, loading it milliseconds.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/planner.hpp"

namespace fs = std::filesystem;

namespace probgrasp::grasp {
namespace {

fs::path cacheFolder() {
  if (const char* env = std::getenv("PROBGRASP_CACHE_DIR"); env && *env) return fs::path(env) / "fc_lut";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "probgrasp" / "fc_lut";
  return fs::temp_directory_path() / "probgrasp-cache" / "fc_lut";
}

// FNV-1a over the canonical text of every parameter that changes the table's values.
std::string paramsKey(const stats::FcLutParams& p) {
  const nlohmann::json j = {{"n_angle", p.n_angle}, {"angle_max_rad", p.angle_max_rad},
                            {"n_ratio", p.n_ratio}, {"ratio_max", p.ratio_max},
                            {"trials", p.trials},   {"friction_angle_deg", p.friction_angle_deg},
                            {"seed", p.seed}};
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : j.dump()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

stats::FcLut loadOrBuildFcLut(const std::string& path, const stats::FcLutParams& params) {
  if (!path.empty()) {
    if (!fs::exists(path)) throwDataError(path, "", "force-closure table not found");
    return stats::FcLut::load(path);
  }
  params.validate();
  const fs::path file = cacheFolder() / (paramsKey(params) + ".bin");
  if (fs::exists(file)) {
    try {
      stats::FcLut lut = stats::FcLut::load(file);
      const auto& q = lut.params();
      if (q.n_angle == params.n_angle && q.n_ratio == params.n_ratio && q.trials == params.trials &&
          q.seed == params.seed && q.angle_max_rad == params.angle_max_rad && q.ratio_max == params.ratio_max &&
          q.friction_angle_deg == params.friction_angle_deg)
        return lut;
      spdlog::warn("{}: cached force-closure table has other parameters; rebuilding", file.string());
    } catch (const Error& e) {
      spdlog::warn("cached force-closure table unusable ({}); rebuilding", e.what());
    }
  }
  spdlog::info("building the force-closure table ({} x {} x {} trials) into {}", params.n_angle, params.n_ratio,
               params.trials, file.string());
  stats::FcLut lut = stats::FcLut::build(params);
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  try {
    lut.save(file);  // atomic: a concurrent or interrupted run never leaves a partial table
  } catch (const Error& e) {
    spdlog::warn("could not cache the force-closure table: {}", e.what());
  }
  return lut;
}

}  // namespace probgrasp::grasp
