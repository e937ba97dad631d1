#pragma once
// Collision maps built once per (robot model, build parameters) and kept on disk, as
// synth: keeps its scenes: $PROBGRASP_CACHE_DIR/collision_map/<name>.pgcmap (+ .kdtree),
// default ~/.cache/probgrasp/collision_map. The thesis's 7.5 deg Panda map takes minutes
// and several GB to build and loads (memory-mapped) in seconds.
#include <filesystem>
#include <string>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {

/// $PROBGRASP_CACHE_DIR/collision_map, else ~/.cache/probgrasp/collision_map.
std::filesystem::path collisionMapCacheDir();

/// The cache file name for (m, p): "<robot>_<step>deg_<16 hex>.pgcmap", the hash over
/// every model number the map depends on (joints, limits, frames, capsules, pairs, ready
/// pose), every build parameter (CollisionMapParams, joint 7 resolved) and the format.
std::string collisionMapCacheName(const RobotModel& m, const CollisionMapParams& p);

struct CachedMapInfo {
  std::string path;         ///< the cache file
  bool built = false;       ///< false: loaded from the cache
  CollisionMapStats stats;  ///< the build's statistics (when built)
};

/// Loads the cached map of (m, p) or builds and stores it (atomically, under a lock file
/// so that concurrent processes build it once). `cache_dir` empty: collisionMapCacheDir().
/// Says on stderr (spdlog warn: visible by default) that it builds and where; a progress bar on a TTY. A
/// cache that cannot be written is a warning, not an error (the map is still returned).
CollisionMap loadOrBuildCollisionMap(const RobotModel& m, const CollisionMapParams& p, CachedMapInfo* info = nullptr,
                                     const std::filesystem::path& cache_dir = {});

}  // namespace probgrasp::robot
