// The collision map's build (thesis 4.5.1, note 19): the validity grid over joints 1-6
// with the joint-1 symmetries of collision_map.hpp, then the surface cells.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::robot {
namespace {
double pointSegmentDistance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((c - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - c).norm();
}

double peakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}
}  // namespace

nlohmann::json CollisionMapStats::toJson() const {
  // Counts as integers in the JSON (the struct keeps doubles for its arithmetic users).
  auto count = [](double v) { return static_cast<std::uint64_t>(v); };
  return {{"grid_counts", counts},
          {"cells", count(cells)},
          {"invalid_cells", count(invalid_cells)},
          {"surface_cells", count(surface_cells)},
          {"build_seconds", build_seconds},
          {"grid_seconds", grid_seconds},
          {"index_seconds", index_seconds},
          {"grid_bytes", count(grid_bytes)},
          {"index_parts", index_parts},
          {"peak_rss_bytes", count(peak_rss_bytes)},
          {"grid_first_value_rad", lower_rad},
          {"grid_last_value_rad", last_value_rad}};
}

GridSpec makeGridSpec(const RobotModel& m, const CollisionMapParams& p) {
  if (m.dof() < kMapDims)
    throwUsageError("robot", fmt::format("the collision map needs at least 6 joints, {} has {}", m.name, m.dof()));
  if (!(p.step_rad > 0)) throwUsageError("CollisionMapParams::step_rad", "must be > 0");
  const bool region = !p.region_lower_rad.empty() || !p.region_upper_rad.empty();
  if (region && (p.region_lower_rad.size() != kMapDims || p.region_upper_rad.size() != kMapDims))
    throwUsageError("CollisionMapParams::region_lower_rad/region_upper_rad", "need 6 values each");
  GridSpec g;
  g.step = p.step_rad;
  for (int j = 0; j < kMapDims; ++j) {
    const double lo = region ? std::max(p.region_lower_rad[j], m.joints[j].lower_rad) : m.joints[j].lower_rad;
    const double hi = region ? std::min(p.region_upper_rad[j], m.joints[j].upper_rad) : m.joints[j].upper_rad;
    if (!(hi >= lo))
      throwUsageError("CollisionMapParams::region_lower_rad/region_upper_rad",
                      fmt::format("empty range for joint {}", j + 1));
    g.lower[j] = lo;
    g.counts[j] = static_cast<int>(std::floor((hi - lo) / p.step_rad + 1e-9)) + 1;
    if (g.counts[j] > 127)
      throwUsageError("CollisionMapParams::step_rad", "more than 127 grid values on one joint (int8 indices)");
  }
  return g;
}

CollisionMapParams collisionMapParamsOf(const CollisionMap& map) {
  const nlohmann::json& h = map.metadata();
  CollisionMapParams p;
  try {
    p.step_rad = map.grid().step;
    p.limit_margin_rad = h.at("limit_margin_rad").get<double>();
    p.min_manipulability = h.at("min_manipulability").get<double>();
    p.frame = h.at("frame").get<std::string>();
    const auto& j7 = h.at("fixed_last_joint_rad");
    p.fixed_last_joint_rad = j7.is_number() ? j7.get<double>() : NAN;
    const auto& table = h.at("table_height_m");
    p.table_height_m = table.is_number() ? table.get<double>() : NAN;
  } catch (const nlohmann::json::exception& e) {
    throwDataError("collision map header", "parameters", e.what());
  }
  return p;
}

std::vector<std::int8_t> surfaceCells(const GridSpec& g, const std::vector<std::uint8_t>& invalid) {
  std::array<size_t, kMapDims> stride{};
  size_t total = 1;
  for (int j = 0; j < kMapDims; ++j) {
    stride[j] = total;
    total *= static_cast<size_t>(g.counts[j]);
  }
  if (invalid.size() != total) throw DataError("surfaceCells: grid size mismatch");
  std::vector<std::int8_t> out;
  std::array<int, kMapDims> idx{};
  for (size_t c = 0; c < total; ++c) {
    size_t rem = c;
    for (int j = 0; j < kMapDims; ++j) {
      idx[j] = static_cast<int>(rem % static_cast<size_t>(g.counts[j]));
      rem /= static_cast<size_t>(g.counts[j]);
    }
    if (!invalid[c]) continue;
    bool surface = false;
    for (int j = 0; j < kMapDims && !surface; ++j) {
      if (idx[j] > 0 && !invalid[c - stride[j]]) surface = true;
      if (idx[j] + 1 < g.counts[j] && !invalid[c + stride[j]]) surface = true;
    }
    if (surface)
      for (int j = 0; j < kMapDims; ++j) out.push_back(static_cast<std::int8_t>(idx[j]));
  }
  return out;
}

CollisionMap buildCollisionMap(const RobotModel& m, const CollisionMapParams& p_in, CollisionMapStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  CollisionMapParams p = p_in;
  if (!std::isfinite(p.fixed_last_joint_rad) && m.dof() > kMapDims) p.fixed_last_joint_rad = m.ready[kMapDims];
  const GridSpec g = makeGridSpec(m, p);
  const int frame = m.frameId(p.frame, "CollisionMapParams::frame");
  const SelfCollisionChecker checker(m, tableObstacles(p));
  const size_t n1 = static_cast<size_t>(g.counts[0]);
  size_t rest = 1;
  for (int j = 1; j < kMapDims; ++j) rest *= static_cast<size_t>(g.counts[j]);
  const size_t total = n1 * rest;
  // Pairs touching link 0 (the base) vary with joint 1; all others are invariant.
  std::vector<int> base_pairs, arm_pairs;
  for (size_t k = 0; k < m.collision_pairs.size(); ++k) {
    const auto [a, b] = m.collision_pairs[k];
    (m.capsules[a].frame == 0 || m.capsules[b].frame == 0 ? base_pairs : arm_pairs).push_back(static_cast<int>(k));
  }
  // Joint-1 rotations of the link-0 capsules (rotating the arm by q1 = rotating link 0 by -q1).
  struct BaseCaps {
    std::vector<Eigen::Vector3d> p0, p1;
  };
  std::vector<BaseCaps> rotated(n1);
  for (size_t i1 = 0; i1 < n1; ++i1) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(-(g.lower[0] + static_cast<double>(i1) * g.step), Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    for (int k : base_pairs) {
      const auto [a, b] = m.collision_pairs[static_cast<size_t>(k)];
      const Capsule& c0 = m.capsules[static_cast<size_t>(m.capsules[a].frame == 0 ? a : b)];
      rotated[i1].p0.push_back(R * c0.p0);
      rotated[i1].p1.push_back(R * c0.p1);
    }
  }
  std::vector<std::uint8_t> limit1(n1);
  for (size_t i1 = 0; i1 < n1; ++i1) {
    const double q1 = g.lower[0] + static_cast<double>(i1) * g.step;
    limit1[i1] = nearJointLimit(m.joints[0], q1, p.limit_margin_rad);
  }
  std::vector<std::uint8_t> invalid(total, 0);
  std::atomic<size_t> n_invalid{0};
  const size_t grain = std::max<size_t>(1, rest / 512);
  Progress progress("collision map", rest);  // stderr, on a TTY only
  parallelForChunks(rest, grain, [&](size_t begin, size_t end) {
    ChainPoses P;
    Eigen::VectorXd q = mapConfiguration(m, p, Eigen::VectorXd::Zero(kMapDims));
    size_t local_invalid = 0;
    for (size_t r = begin; r < end; ++r) {
      size_t rem = r;
      bool inv = false;
      for (int j = 1; j < kMapDims; ++j) {
        const int ij = static_cast<int>(rem % static_cast<size_t>(g.counts[j]));
        rem /= static_cast<size_t>(g.counts[j]);
        q[j] = g.lower[j] + ij * g.step;
        if (nearJointLimit(m.joints[j], q[j], p.limit_margin_rad)) inv = true;
      }
      q[0] = 0.0;
      std::uint8_t* cells = invalid.data() + r * n1;
      if (!inv) {
        forwardKinematics(m, q, P);
        inv = manipulability(jacobian(m, P, frame)) < p.min_manipulability;
        for (size_t k = 0; !inv && k < arm_pairs.size(); ++k) inv = checker.pairDistance(P, arm_pairs[k]) < 0;
        // The table plane is joint-1 invariant too (rotation about z keeps heights).
        if (!inv) inv = checker.obstacleDistance(P) < 0;
      }
      if (inv) {
        std::memset(cells, 1, n1);
        local_invalid += n1;
        continue;
      }
      for (size_t i1 = 0; i1 < n1; ++i1) cells[i1] = limit1[i1];
      for (size_t kk = 0; kk < base_pairs.size(); ++kk) {
        const auto [a, b] = m.collision_pairs[static_cast<size_t>(base_pairs[kk])];
        const int distal = m.capsules[a].frame == 0 ? b : a;
        const int base = m.capsules[a].frame == 0 ? a : b;
        Eigen::Vector3d d0, d1;
        checker.capsuleInBase(P, distal, d0, d1);
        const Capsule& cb = m.capsules[static_cast<size_t>(base)];
        const double rsum = cb.radius_m + m.capsules[static_cast<size_t>(distal)].radius_m;
        // Link 0's capsule, rotated about z, stays in the ball (centre on the z axis).
        const Eigen::Vector3d centre(0, 0, 0.5 * (cb.p0.z() + cb.p1.z()));
        const double reach = std::max((cb.p0 - centre).norm(), (cb.p1 - centre).norm());
        if (pointSegmentDistance(centre, d0, d1) - reach - rsum > 0) continue;
        for (size_t i1 = 0; i1 < n1; ++i1)
          if (!cells[i1] && segmentSegmentDistance(rotated[i1].p0[kk], rotated[i1].p1[kk], d0, d1) - rsum < 0)
            cells[i1] = 1;
      }
      for (size_t i1 = 0; i1 < n1; ++i1) local_invalid += cells[i1];
    }
    n_invalid += local_invalid;
    progress.advance(end - begin);
  });
  progress.finish();
  std::vector<std::int8_t> surface = surfaceCells(g, invalid);
  const double grid_bytes = static_cast<double>(invalid.size());
  invalid.clear();
  invalid.shrink_to_fit();
  nlohmann::json meta = {
      {"robot", m.name},
      {"step_rad", p.step_rad},
      {"limit_margin_rad", p.limit_margin_rad},
      {"min_manipulability", p.min_manipulability},
      {"frame", p.frame},
      {"fixed_last_joint_rad", p.fixed_last_joint_rad},
      {"table_height_m", std::isfinite(p.table_height_m) ? nlohmann::json(p.table_height_m) : nlohmann::json()},
      {"leaf_size", p.leaf_size},
      {"index_parts", p.index_parts}};
  CollisionMap map = collisionMapFromCells(g, std::move(surface), meta);
  const auto t_index = std::chrono::steady_clock::now();
  const double grid_s = std::chrono::duration<double>(t_index - t0).count();
  if (p.leaf_size > 0) map.buildIndex(p.leaf_size, p.index_parts);
  if (stats) {
    stats->index_parts = map.indexParts();
    for (int j = 0; j < kMapDims; ++j) {
      stats->lower_rad[static_cast<size_t>(j)] = g.lower[static_cast<size_t>(j)];
      stats->last_value_rad[static_cast<size_t>(j)] =
          g.lower[static_cast<size_t>(j)] + (g.counts[static_cast<size_t>(j)] - 1) * g.step;
    }
    stats->counts = g.counts;
    stats->cells = static_cast<double>(total);
    stats->invalid_cells = static_cast<double>(n_invalid.load());
    stats->surface_cells = static_cast<double>(map.size());
    stats->grid_bytes = grid_bytes;
    stats->build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->grid_seconds = grid_s;
    stats->index_seconds = stats->build_seconds - grid_s;
    stats->peak_rss_bytes = peakRssBytes();
  }
  return map;
}

}  // namespace probgrasp::robot
