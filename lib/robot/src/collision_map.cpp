#include "probgrasp/robot/collision_map.hpp"

#include <sys/mman.h>
#include <sys/resource.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <utility>

#include <fmt/format.h>
#include <nanoflann.hpp>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::robot {
namespace {
constexpr char kMagic[] = "PGCMAP1";
constexpr char kTreeMagic[8] = {'P', 'G', 'C', 'K', 'D', 'T', '2', '\0'};  // sidecar: subtrees

double pointSegmentDistance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((c - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - c).norm();
}

struct Dataset {
  const std::int8_t* pts = nullptr;
  size_t n = 0;
  size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(size_t i, size_t d) const { return static_cast<float>(pts[i * kMapDims + d]); }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Dataset, float, std::uint32_t>, Dataset,
                                                 kMapDims, std::uint32_t>;

// The k-best list nanoflann fills, shared by all subtrees: a subtree's local positions are
// shifted by its first cell, so its search prunes with the global k-th distance.
// A max-heap of (squared distance, cell) instead of nanoflann's KNNResultSet, whose sorted
// insertion shifts up to k entries per accepted point (k = 500 here); the heap costs
// O(log k) per point and is sorted once at the end. Exact: the same points survive.
class SharedKnnHeap {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  using Entry = std::pair<float, std::uint32_t>;
  SharedKnnHeap(Entry* heap, size_t k) : heap_(heap), k_(k) {}
  void setOffset(std::uint32_t offset) { offset_ = offset; }
  bool addPoint(float d, std::uint32_t i) {
    const Entry e{d, i + offset_};
    if (n_ < k_) {
      heap_[n_++] = e;
      std::push_heap(heap_, heap_ + n_);
    } else if (e < heap_[0]) {
      std::pop_heap(heap_, heap_ + k_);
      heap_[k_ - 1] = e;
      std::push_heap(heap_, heap_ + k_);
    }
    return true;
  }
  float worstDist() const { return n_ == k_ ? heap_[0].first : std::numeric_limits<float>::max(); }
  bool full() const { return n_ == k_; }
  size_t size() const { return n_; }
  /// Ascending (distance, cell) after the search.
  void sortAscending() { std::sort_heap(heap_, heap_ + n_); }

 private:
  Entry* heap_;
  size_t k_;
  size_t n_ = 0;
  std::uint32_t offset_ = 0;
};

int defaultParts(size_t n) { return static_cast<int>(std::clamp<size_t>(n / 25000000 + 1, 1, 16)); }
}  // namespace

struct CollisionMap::Index {
  struct Part {
    size_t offset = 0;
    Dataset data;
    std::array<float, kMapDims> lo{}, hi{};  ///< bounding box of the part's cells (grid units)
    std::unique_ptr<Tree> tree;
  };
  std::vector<Part> parts;
  int leaf = 0;
  void rebase(const std::int8_t* pts) {
    for (Part& part : parts) part.data.pts = pts + part.offset * kMapDims;
  }
};

namespace {
// Splits [0, n) into `parts` contiguous slices and fills their datasets and bounding boxes.
std::vector<CollisionMap::Index::Part> sliceParts(const std::int8_t* pts, size_t n, int parts) {
  std::vector<CollisionMap::Index::Part> out(static_cast<size_t>(parts));
  for (size_t i = 0; i < out.size(); ++i) {
    const size_t a = n * i / out.size(), b = n * (i + 1) / out.size();
    out[i].offset = a;
    out[i].data = Dataset{pts + a * kMapDims, b - a};
  }
  parallelForChunks(out.size(), 1, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      auto& part = out[i];
      part.lo.fill(127);
      part.hi.fill(-128);
      for (size_t c = 0; c < part.data.n; ++c)
        for (int j = 0; j < kMapDims; ++j) {
          const float v = part.data.pts[c * kMapDims + static_cast<size_t>(j)];
          part.lo[static_cast<size_t>(j)] = std::min(part.lo[static_cast<size_t>(j)], v);
          part.hi[static_cast<size_t>(j)] = std::max(part.hi[static_cast<size_t>(j)], v);
        }
    }
  });
  return out;
}

std::unique_ptr<Tree> emptyTree(const Dataset& data, int leaf) {
  // SkipInitialBuildIndex: the constructor would otherwise build (and we build or load next).
  return std::make_unique<Tree>(
      kMapDims, data,
      nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(leaf), nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
}

double peakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}
}  // namespace

nlohmann::json CollisionMapStats::toJson() const {
  return {{"grid_counts", counts},      {"cells", cells},
          {"invalid_cells", invalid_cells}, {"surface_cells", surface_cells},
          {"build_seconds", build_seconds}, {"grid_seconds", grid_seconds},
          {"index_seconds", index_seconds}, {"grid_bytes", grid_bytes},
          {"index_parts", index_parts},     {"peak_rss_bytes", peak_rss_bytes},
          {"grid_first_value_rad", lower_rad}, {"grid_last_value_rad", last_value_rad}};
}

GridSpec makeGridSpec(const RobotModel& m, const CollisionMapParams& p) {
  if (m.dof() < kMapDims) throwUsageError("robot", fmt::format("the collision map needs at least 6 joints, {} has {}", m.name, m.dof()));
  if (!(p.step_rad > 0)) throwUsageError("CollisionMapParams::step_rad", "must be > 0");
  const bool region = !p.region_lower_rad.empty() || !p.region_upper_rad.empty();
  if (region && (p.region_lower_rad.size() != kMapDims || p.region_upper_rad.size() != kMapDims))
    throwUsageError("CollisionMapParams::region_lower_rad/region_upper_rad", "need 6 values each");
  GridSpec g;
  g.step = p.step_rad;
  for (int j = 0; j < kMapDims; ++j) {
    const double lo = region ? std::max(p.region_lower_rad[j], m.joints[j].lower_rad) : m.joints[j].lower_rad;
    const double hi = region ? std::min(p.region_upper_rad[j], m.joints[j].upper_rad) : m.joints[j].upper_rad;
    if (!(hi >= lo)) throwUsageError("CollisionMapParams::region_lower_rad/region_upper_rad", fmt::format("empty range for joint {}", j + 1));
    g.lower[j] = lo;
    g.counts[j] = static_cast<int>(std::floor((hi - lo) / p.step_rad + 1e-9)) + 1;
    if (g.counts[j] > 127) throwUsageError("CollisionMapParams::step_rad", "more than 127 grid values on one joint (int8 indices)");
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
    const Eigen::Matrix3d R = Eigen::AngleAxisd(-(g.lower[0] + static_cast<double>(i1) * g.step), Eigen::Vector3d::UnitZ()).toRotationMatrix();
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
          if (!cells[i1] && segmentSegmentDistance(rotated[i1].p0[kk], rotated[i1].p1[kk], d0, d1) - rsum < 0) cells[i1] = 1;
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
  nlohmann::json meta = {{"robot", m.name},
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
      stats->last_value_rad[static_cast<size_t>(j)] = g.lower[static_cast<size_t>(j)] + (g.counts[static_cast<size_t>(j)] - 1) * g.step;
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

CollisionMap::CollisionMap() = default;
CollisionMap::~CollisionMap() {
  index_.reset();
  if (mapping_) munmap(mapping_, mapping_bytes_);
}
CollisionMap::CollisionMap(CollisionMap&& o) noexcept { *this = std::move(o); }
CollisionMap& CollisionMap::operator=(CollisionMap&& o) noexcept {
  if (this == &o) return *this;
  index_.reset();
  if (mapping_) munmap(mapping_, mapping_bytes_);
  grid_ = o.grid_;
  owned_ = std::move(o.owned_);
  mapping_ = o.mapping_;
  mapping_bytes_ = o.mapping_bytes_;
  points_ = mapping_ ? o.points_ : owned_.data();
  count_ = o.count_;
  meta_ = std::move(o.meta_);
  index_ = std::move(o.index_);
  if (index_) index_->rebase(points_);
  o.mapping_ = nullptr;
  o.points_ = nullptr;
  o.count_ = 0;
  return *this;
}

CollisionMap collisionMapFromCells(const GridSpec& g, std::vector<std::int8_t> cells, nlohmann::json meta) {
  CollisionMap map;
  map.grid_ = g;
  map.owned_ = std::move(cells);
  map.points_ = map.owned_.data();
  map.count_ = map.owned_.size() / kMapDims;
  map.meta_ = std::move(meta);
  return map;
}

Eigen::VectorXd CollisionMap::configuration(size_t i) const {
  Eigen::VectorXd q(kMapDims);
  for (int j = 0; j < kMapDims; ++j) q[j] = grid_.lower[j] + cell(i)[j] * grid_.step;
  return q;
}

void CollisionMap::buildIndex(int leaf_size, int parts) {
  if (leaf_size < 1) throwUsageError("CollisionMapParams::leaf_size", "must be >= 1");
  if (parts <= 0) parts = defaultParts(count_);
  parts = static_cast<int>(std::min<size_t>({static_cast<size_t>(parts), std::max<size_t>(count_, 1), 64}));
  index_.reset();
  auto index = std::make_unique<Index>();
  index->leaf = leaf_size;
  if (count_ > std::numeric_limits<std::uint32_t>::max()) throw DataError("collision map: more than 2^32 cells");
  if (count_ > 0) {
    index->parts = sliceParts(points_, count_, parts);
    for (auto& part : index->parts) part.tree = emptyTree(part.data, leaf_size);
    // One task per subtree: each build is nanoflann's own (sequential) one.
    parallelForChunks(index->parts.size(), 1, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) index->parts[i].tree->buildIndex();
    });
  }
  index_ = std::move(index);
  orderCellsAsIndex();
}

// nanoflann 1.4 leaves the points where they are and reaches them through its permutation
// vAcc, so the ~100 points of one leaf lie scattered over a 140 MB slice of the 2 GB cell
// array: a k = 500 query touching thousands of them was bound by cache and TLB misses.
// Storing the cells in the trees' order (and setting vAcc to the identity) makes every leaf
// one contiguous run. Same points, same trees, same neighbours; the cell numbering changes
// (knn indices refer to cell(i) of this map, and a saved map keeps this order, so its
// sidecar loads without any reordering).
void CollisionMap::orderCellsAsIndex() {
  if (!index_) return;
  bool identity = true;
  for (const auto& part : index_->parts) {
    const auto& perm = part.tree->vAcc;
    for (size_t i = 0; i < perm.size() && identity; ++i) identity = perm[i] == i;
    if (!identity) break;
  }
  if (identity) return;
  std::vector<std::int8_t> ordered(count_ * kMapDims);
  parallelForChunks(index_->parts.size(), 1, [&](size_t begin, size_t end) {
    for (size_t p = begin; p < end; ++p) {
      auto& part = index_->parts[p];
      auto& perm = part.tree->vAcc;
      std::int8_t* dst = ordered.data() + part.offset * kMapDims;
      for (size_t i = 0; i < perm.size(); ++i) {
        std::memcpy(dst + i * kMapDims, part.data.pts + static_cast<size_t>(perm[i]) * kMapDims, kMapDims);
        perm[i] = static_cast<std::uint32_t>(i);
      }
    }
  });
  owned_ = std::move(ordered);
  if (mapping_) munmap(mapping_, mapping_bytes_);
  mapping_ = nullptr;
  mapping_bytes_ = 0;
  points_ = owned_.data();
  index_->rebase(points_);
}

int CollisionMap::indexParts() const { return index_ ? static_cast<int>(index_->parts.size()) : 0; }
int CollisionMap::leafSize() const { return index_ ? index_->leaf : 0; }

double CollisionMap::indexBytes() const {
  double bytes = 0;
  if (index_)
    for (const auto& part : index_->parts) bytes += static_cast<double>(part.tree->usedMemory(*part.tree));
  return bytes;
}

void CollisionMap::knn(const Eigen::VectorXd& q, size_t k, std::vector<std::uint32_t>& idx, std::vector<float>& dist) const {
  idx.clear();
  dist.clear();
  if (!index_ || index_->parts.empty() || count_ == 0 || k == 0) return;
  float x[kMapDims];
  for (int j = 0; j < kMapDims; ++j) x[j] = static_cast<float>((q[j] - grid_.lower[j]) / grid_.step);
  k = std::min(k, count_);
  // Squared distance from x to each subtree's box; nearest box first.
  constexpr size_t kMaxParts = 64;
  std::array<std::pair<float, std::uint32_t>, kMaxParts> order{};
  const size_t np = std::min(index_->parts.size(), kMaxParts);
  for (size_t i = 0; i < np; ++i) {
    const auto& part = index_->parts[i];
    float d2 = 0;
    for (size_t j = 0; j < kMapDims; ++j) {
      const float e = x[j] < part.lo[j] ? part.lo[j] - x[j] : (x[j] > part.hi[j] ? x[j] - part.hi[j] : 0.f);
      d2 += e * e;
    }
    order[i] = {d2, static_cast<std::uint32_t>(i)};
  }
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(np));
  // One scratch heap per thread, grown once: no allocation per query.
  thread_local std::vector<SharedKnnHeap::Entry> scratch;
  if (scratch.size() < k) scratch.resize(k);
  SharedKnnHeap result(scratch.data(), k);
  for (size_t o = 0; o < np; ++o) {
    if (result.full() && order[o].first > result.worstDist()) break;
    const auto& part = index_->parts[order[o].second];
    result.setOffset(static_cast<std::uint32_t>(part.offset));
    part.tree->findNeighbors(result, x, nanoflann::SearchParams());
  }
  result.sortAscending();
  const size_t found = result.size();
  idx.resize(found);
  dist.resize(found);
  const float step = static_cast<float>(grid_.step);
  for (size_t i = 0; i < found; ++i) {
    idx[i] = scratch[i].second;
    dist[i] = std::sqrt(scratch[i].first) * step;
  }
}

void saveCollisionMap(const CollisionMap& map, const std::string& path) {
  nlohmann::json h = map.meta_;
  h["format"] = kMagic;
  h["lower_rad"] = map.grid_.lower;
  h["counts"] = map.grid_.counts;
  h["step_rad"] = map.grid_.step;
  h["cells"] = map.count_;
  std::string header = h.dump();
  // Pad so the int8 payload starts at a 64-byte boundary.
  header.push_back('\n');
  while (header.size() % 64 != 0) header.insert(header.size() - 1, " ");
  // Streamed, not concatenated: the full map's cells are 2 GB.
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(header.data(), static_cast<std::streamsize>(header.size()));
    os.write(reinterpret_cast<const char*>(map.points_), static_cast<std::streamsize>(map.count_ * kMapDims));
  });
  // The KD-subtrees (nanoflann saveIndex: permutation + nodes) beside it, so loading skips the build.
  if (map.index_ && !map.index_->parts.empty()) {
    writeFileAtomically(path + ".kdtree", [&](std::ostream& os) {
      const std::int32_t leaf = map.index_->leaf;
      const std::uint64_t n = map.count_;
      const std::int32_t parts = static_cast<std::int32_t>(map.index_->parts.size());
      os.write(kTreeMagic, sizeof kTreeMagic);
      os.write(reinterpret_cast<const char*>(&leaf), sizeof leaf);
      os.write(reinterpret_cast<const char*>(&n), sizeof n);
      os.write(reinterpret_cast<const char*>(&parts), sizeof parts);
      for (const auto& part : map.index_->parts) {
        const std::uint64_t off = part.offset, cnt = part.data.n;
        os.write(reinterpret_cast<const char*>(&off), sizeof off);
        os.write(reinterpret_cast<const char*>(&cnt), sizeof cnt);
        os.write(reinterpret_cast<const char*>(part.lo.data()), sizeof(float) * kMapDims);
        os.write(reinterpret_cast<const char*>(part.hi.data()), sizeof(float) * kMapDims);
        part.tree->saveIndex(os);
      }
    });
  }
}

namespace {
// Reads the `.kdtree` sidecar when it belongs to this map and has the wanted leaf size;
// nullptr otherwise (the caller rebuilds).
std::unique_ptr<CollisionMap::Index> loadIndexSidecar(const std::string& path, const std::int8_t* pts, size_t count, int want_leaf) {
  std::ifstream side(path, std::ios::binary);
  char magic[sizeof kTreeMagic] = {};
  std::int32_t leaf = 0, parts = 0;
  std::uint64_t n = 0;
  if (!side || !side.read(magic, sizeof magic) || std::memcmp(magic, kTreeMagic, sizeof magic) != 0) return nullptr;
  if (!side.read(reinterpret_cast<char*>(&leaf), sizeof leaf) || !side.read(reinterpret_cast<char*>(&n), sizeof n) ||
      !side.read(reinterpret_cast<char*>(&parts), sizeof parts))
    throwDataError(path, "header", "truncated KD-tree file");
  if (leaf != want_leaf || n != count || n == 0) return nullptr;
  if (parts < 1 || parts > 64) throwDataError(path, "parts", fmt::format("{} subtrees (expected 1..64)", parts));
  auto index = std::make_unique<CollisionMap::Index>();
  index->leaf = leaf;
  index->parts.resize(static_cast<size_t>(parts));
  std::uint64_t expect_offset = 0;
  for (auto& part : index->parts) {
    std::uint64_t off = 0, cnt = 0;
    side.read(reinterpret_cast<char*>(&off), sizeof off);
    side.read(reinterpret_cast<char*>(&cnt), sizeof cnt);
    side.read(reinterpret_cast<char*>(part.lo.data()), sizeof(float) * kMapDims);
    side.read(reinterpret_cast<char*>(part.hi.data()), sizeof(float) * kMapDims);
    if (!side || off != expect_offset || cnt > n - off) throwDataError(path, "parts", "subtree ranges do not tile the cells");
    expect_offset += cnt;
    part.offset = off;
    part.data = Dataset{pts + off * kMapDims, cnt};
    part.tree = emptyTree(part.data, leaf);
    part.tree->loadIndex(side);
    if (!side) throwDataError(path, "", "truncated KD-tree file");
  }
  if (expect_offset != n) throwDataError(path, "parts", "subtree ranges do not tile the cells");
  return index;
}
}  // namespace

CollisionMap loadCollisionMap(const std::string& path, int leaf_size) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throwDataError(path, "", "cannot open collision map");
  const off_t bytes = ::lseek(fd, 0, SEEK_END);
  void* mem = bytes > 0 ? ::mmap(nullptr, static_cast<size_t>(bytes), PROT_READ, MAP_PRIVATE, fd, 0) : MAP_FAILED;
  ::close(fd);
  if (mem == MAP_FAILED) throwDataError(path, "", "cannot memory-map collision map");
  CollisionMap map;
  map.mapping_ = mem;
  map.mapping_bytes_ = static_cast<size_t>(bytes);
  const char* c = static_cast<const char*>(mem);
  const void* nl = std::memchr(c, '\n', std::min<size_t>(static_cast<size_t>(bytes), 1 << 20));
  if (!nl) throwDataError(path, "header", "no header line");
  const size_t hlen = static_cast<size_t>(static_cast<const char*>(nl) - c) + 1;
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(std::string(c, hlen));
    if (h.at("format") != kMagic) throwDataError(path, "format", "not a probgrasp collision map");
    map.grid_.lower = h.at("lower_rad").get<std::array<double, kMapDims>>();
    map.grid_.counts = h.at("counts").get<std::array<int, kMapDims>>();
    map.grid_.step = h.at("step_rad").get<double>();
    map.count_ = h.at("cells").get<size_t>();
  } catch (const nlohmann::json::exception& e) {
    throwDataError(path, "header", e.what());
  }
  if (hlen + map.count_ * kMapDims != static_cast<size_t>(bytes)) throwDataError(path, "cells", "file size does not match the header");
  map.points_ = reinterpret_cast<const std::int8_t*>(c + hlen);
  for (size_t i = 0; i < map.count_ * kMapDims; ++i)
    if (map.points_[i] < 0 || map.points_[i] >= map.grid_.counts[i % kMapDims]) throwDataError(path, "cells", fmt::format("cell {} out of grid", i / kMapDims));
  map.meta_ = h;
  const int want = leaf_size > 0 ? leaf_size : h.value("leaf_size", 100);
  map.index_ = loadIndexSidecar(path + ".kdtree", map.points_, map.count_, want);
  if (map.index_) {
    map.orderCellsAsIndex();  // a map saved before cells were stored in tree order
    return map;
  }
  map.buildIndex(want, h.value("index_parts", 0));
  return map;
}

}  // namespace probgrasp::robot
