// The collision map's cells and their k-NN index (note 19): KD-subtrees over slices of the
// cells, built in parallel, searched with one shared k-best heap (eq 85-87's neighbours).
#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "collision_map_index_impl.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::robot {
namespace {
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

}  // namespace

std::unique_ptr<Tree> emptyTree(const Dataset& data, int leaf) {
  // SkipInitialBuildIndex: the constructor would otherwise build (and we build or load next).
  return std::make_unique<Tree>(
      kMapDims, data,
      nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(leaf),
                                                nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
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

void CollisionMap::knn(const Eigen::VectorXd& q, size_t k, std::vector<std::uint32_t>& idx,
                       std::vector<float>& dist) const {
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

}  // namespace probgrasp::robot
