#include "probgrasp/robot/knn_cache.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "probgrasp/core/error.hpp"

namespace probgrasp::robot {
namespace {
// Float slack of the tree's distances (float squared grid distances, relative error ~1e-7
// on distances of at most a few rad): the cache bound is tightened by this much.
constexpr double kSlackRad = 1e-5;
}  // namespace

KnnCache::KnnCache(const CollisionMap& map, size_t k, size_t k_cache)
    : map_(&map), k_(k), k_cache_(std::max(k, k_cache)) {
  if (k == 0) throwUsageError("KnnCache::k", "must be >= 1");
  cached_idx_.reserve(k_cache_);
  cached_dist_.reserve(k_cache_);
  cached_q_.reserve(k_cache_);
  scratch_.reserve(k_cache_);
}

void KnnCache::refill(const Eigen::VectorXd& q) {
  map_->knn(q, k_cache_, cached_idx_, cached_dist_);
  cached_q_.resize(cached_idx_.size());
  const GridSpec& g = map_->grid();
  for (size_t i = 0; i < cached_idx_.size(); ++i) {
    const std::int8_t* c = map_->cell(cached_idx_[i]);
    for (int j = 0; j < kMapDims; ++j) cached_q_[i][j] = g.lower[static_cast<size_t>(j)] + c[j] * g.step;
  }
  for (int j = 0; j < kMapDims; ++j) centre_[j] = q[j];
  // Fewer than k_cache cells returned = the whole map is cached: every answer is exact.
  radius_ = cached_idx_.size() < k_cache_ ? std::numeric_limits<double>::infinity()
                                          : static_cast<double>(cached_dist_.back()) - kSlackRad;
  filled_ = true;
}

bool KnnCache::answerFromCache(const Eigen::Matrix<double, kMapDims, 1>& q, std::vector<std::uint32_t>& idx,
                               std::vector<float>& dist) {
  const double delta = (q - centre_).norm();
  if (!(delta < radius_)) return false;
  scratch_.resize(cached_q_.size());
  for (size_t i = 0; i < cached_q_.size(); ++i) scratch_[i] = {(cached_q_[i] - q).norm(), cached_idx_[i]};
  const size_t k = std::min(k_, scratch_.size());
  if (k == 0) return true;
  std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(k - 1), scratch_.end());
  if (scratch_[k - 1].first > radius_ - delta) return false;  // an uncached cell might be nearer
  std::sort(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(k));
  idx.resize(k);
  dist.resize(k);
  for (size_t i = 0; i < k; ++i) {
    idx[i] = scratch_[i].second;
    dist[i] = static_cast<float>(scratch_[i].first);
  }
  return true;
}

void KnnCache::knn(const Eigen::VectorXd& q_in, std::vector<std::uint32_t>& idx, std::vector<float>& dist) {
  idx.clear();
  dist.clear();
  if (map_->size() == 0) return;
  if (q_in.size() < kMapDims) throwUsageError("q", "needs at least 6 joint values");
  const Eigen::Matrix<double, kMapDims, 1> q = q_in.head<kMapDims>();
  if (filled_ && answerFromCache(q, idx, dist)) {
    ++hits_;
    return;
  }
  ++misses_;
  refill(q_in);
  // The tree's own answer: the first k of the k_cache (ascending).
  const size_t k = std::min(k_, cached_idx_.size());
  idx.assign(cached_idx_.begin(), cached_idx_.begin() + static_cast<std::ptrdiff_t>(k));
  dist.assign(cached_dist_.begin(), cached_dist_.begin() + static_cast<std::ptrdiff_t>(k));
}

}  // namespace probgrasp::robot
