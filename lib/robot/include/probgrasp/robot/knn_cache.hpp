#pragma once
// Exact k nearest surface cells along a path (the controller queries at 1 kHz while the
// arm moves about a milliradian per step): the last tree query fetched the k_cache >= k
// nearest cells of a centre c, D = their largest distance. Every other cell is at least D
// from c, so for a query q with ||q - c|| = delta it is at least D - delta from q (triangle
// inequality). When the k-th smallest distance from q to the cached cells is <= D - delta,
// no uncached cell can beat it and the cached answer is the exact k-NN; otherwise the tree
// is queried again around q.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "probgrasp/robot/collision_map.hpp"

namespace probgrasp::robot {

class KnnCache {
 public:
  /// k neighbours per query out of k_cache cached ones (k_cache < k is raised to k).
  KnnCache(const CollisionMap& map, size_t k, size_t k_cache = 2000);
  /// Same contract as CollisionMap::knn (first 6 joints of q, ascending L2 distances [rad]).
  void knn(const Eigen::VectorXd& q, std::vector<std::uint32_t>& idx, std::vector<float>& dist_rad);
  size_t hits() const { return hits_; }      ///< answered from the cache
  size_t misses() const { return misses_; }  ///< needed a tree query

 private:
  bool answerFromCache(const Eigen::Matrix<double, kMapDims, 1>& q, std::vector<std::uint32_t>& idx,
                       std::vector<float>& dist);
  void refill(const Eigen::VectorXd& q);

  const CollisionMap* map_;
  size_t k_, k_cache_;
  bool filled_ = false;
  Eigen::Matrix<double, kMapDims, 1> centre_ = Eigen::Matrix<double, kMapDims, 1>::Zero();
  double radius_ = 0;  ///< distance of the farthest cached cell from centre_ [rad] (infinite: all cells cached)
  std::vector<std::uint32_t> cached_idx_;
  std::vector<float> cached_dist_;
  std::vector<Eigen::Matrix<double, kMapDims, 1>> cached_q_;
  std::vector<std::pair<double, std::uint32_t>> scratch_;  ///< (distance, cell), reused
  size_t hits_ = 0, misses_ = 0;
};

}  // namespace probgrasp::robot
