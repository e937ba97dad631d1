#include "probgrasp/robot/collision_map_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <functional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp::robot {
namespace {
constexpr int kCacheFormat = 1;  // bump when the build's definition of a cell changes

nlohmann::json isometryJson(const Eigen::Isometry3d& T) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) j.push_back(T.matrix()(r, c));
  return j;
}

nlohmann::json vecJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Everything of the model the map's cells depend on.
nlohmann::json modelKey(const RobotModel& m) {
  nlohmann::json j = {{"name", m.name}, {"T_last_flange", isometryJson(m.T_last_flange)}};
  for (const Joint& jt : m.joints)
    j["joints"].push_back({isometryJson(jt.pre), isometryJson(jt.post), vecJson(jt.axis), jt.theta_sign,
                           jt.theta_offset_rad, jt.lower_rad, jt.upper_rad});
  for (const NamedFrame& f : m.frames) j["frames"].push_back({f.name, isometryJson(f.T_flange_frame)});
  j["ready"] = std::vector<double>(m.ready.data(), m.ready.data() + m.ready.size());
  for (const Capsule& c : m.capsules) j["capsules"].push_back({c.frame, vecJson(c.p0), vecJson(c.p1), c.radius_m});
  j["pairs"] = m.collision_pairs;
  return j;
}

nlohmann::json paramsKey(const RobotModel& m, const CollisionMapParams& p) {
  const double q7 =
      std::isfinite(p.fixed_last_joint_rad) ? p.fixed_last_joint_rad : (m.dof() > kMapDims ? m.ready[kMapDims] : NAN);
  auto finiteOrNull = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"step_rad", p.step_rad},
          {"limit_margin_rad", p.limit_margin_rad},
          {"min_manipulability", p.min_manipulability},
          {"frame", p.frame},
          {"fixed_last_joint_rad", finiteOrNull(q7)},
          {"table_height_m", finiteOrNull(p.table_height_m)},
          {"region_lower_rad", p.region_lower_rad},
          {"region_upper_rad", p.region_upper_rad},
          {"leaf_size", p.leaf_size},
          {"index_parts", p.index_parts}};
}

// An exclusive flock held for the object's lifetime (released on close, also on a crash).
class LockFile {
 public:
  explicit LockFile(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT, 0644)) {
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~LockFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  LockFile(const LockFile&) = delete;
  LockFile& operator=(const LockFile&) = delete;

 private:
  int fd_;
};
}  // namespace

fs::path collisionMapCacheDir() {
  if (const char* env = std::getenv("PROBGRASP_CACHE_DIR"); env && *env) return fs::path(env) / "collision_map";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "probgrasp" / "collision_map";
  return fs::temp_directory_path() / "probgrasp-cache" / "collision_map";
}

std::string collisionMapCacheName(const RobotModel& m, const CollisionMapParams& p) {
  const std::string key =
      nlohmann::json({{"format", kCacheFormat}, {"model", modelKey(m)}, {"params", paramsKey(m, p)}}).dump();
  // libstdc++'s std::hash<std::string> is unseeded (the same value in every run); another
  // standard library only means one rebuild.
  const auto h = static_cast<unsigned long long>(std::hash<std::string>{}(key));
  std::string step = fmt::format("{:g}", p.step_rad * 180.0 / M_PI);
  for (char& c : step)
    if (c == '.') c = 'p';
  return fmt::format("{}_{}deg_{:016x}.pgcmap", m.name, step, h);
}

CollisionMap loadOrBuildCollisionMap(const RobotModel& m, const CollisionMapParams& p, CachedMapInfo* info,
                                     const fs::path& cache_dir) {
  const fs::path dir = cache_dir.empty() ? collisionMapCacheDir() : cache_dir;
  const fs::path file = dir / collisionMapCacheName(m, p);
  CachedMapInfo local;
  CachedMapInfo& out = info ? *info : local;
  out = CachedMapInfo{};
  out.path = file.string();
  std::error_code ec;
  if (fs::exists(file, ec)) return loadCollisionMap(file.string(), p.leaf_size);  // complete: written by rename only
  fs::create_directories(dir, ec);
  if (ec) {
    spdlog::warn("cannot create the collision-map cache {} ({}); building without caching", dir.string(), ec.message());
    out.built = true;
    out.path.clear();
    return buildCollisionMap(m, p, &out.stats);
  }
  const LockFile lock(file.string() + ".lock");
  if (fs::exists(file, ec)) return loadCollisionMap(file.string(), p.leaf_size);  // another process built it meanwhile
  spdlog::warn(
      "building the {} collision map at {:g} deg into {} (once; the thesis's 7.5 deg Panda map takes minutes and GBs)",
      m.name, p.step_rad * 180.0 / M_PI, file.string());
  CollisionMap map = buildCollisionMap(m, p, &out.stats);
  out.built = true;
  try {
    saveCollisionMap(map, file.string());
  } catch (const Error& e) {
    spdlog::warn("could not cache the collision map: {}", e.what());
    out.path.clear();
  }
  return map;
}

}  // namespace probgrasp::robot
