#include "probgrasp/eval/nearest.hpp"

#include <cmath>

#include <nanoflann.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::eval {
namespace {
struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*pts)[i][static_cast<Eigen::Index>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3, size_t>;
}  // namespace

struct PointIndex::Impl {
  std::vector<Eigen::Vector3f> points;
  CloudAdaptor adaptor;
  std::unique_ptr<Tree> tree;
};

PointIndex::PointIndex(std::vector<Eigen::Vector3f> points) : impl_(std::make_unique<Impl>()) {
  impl_->points = std::move(points);
  impl_->adaptor.pts = &impl_->points;
  if (!impl_->points.empty()) {
    impl_->tree = std::make_unique<Tree>(3, impl_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    impl_->tree->buildIndex();
  }
}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

size_t PointIndex::size() const { return impl_->points.size(); }

double PointIndex::nearest(const Eigen::Vector3f& q, size_t* index) const {
  if (!impl_->tree) throwDataError("", "nearest neighbour", "the reference point cloud is empty");
  size_t idx = 0;
  float d2 = 0;
  impl_->tree->knnSearch(q.data(), 1, &idx, &d2);
  if (index) *index = idx;
  // Recompute in double from the found point: the distance does not depend on the
  // tree's float accumulation order.
  return (impl_->points[idx].cast<double>() - q.cast<double>()).norm();
}

std::vector<double> nearestDistances(const std::vector<Eigen::Vector3f>& query, const PointIndex& reference) {
  std::vector<double> d(query.size(), 0.0);
  if (query.empty()) return d;
  if (reference.empty()) throwDataError("", "nearest neighbour", "the reference point cloud is empty");
  parallelForChunks(query.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) d[i] = reference.nearest(query[i]);
  });
  return d;
}

std::vector<double> nearestDistances(const std::vector<Eigen::Vector3f>& query,
                                     const std::vector<Eigen::Vector3f>& reference) {
  if (query.empty()) return {};
  return nearestDistances(query, PointIndex(reference));
}

}  // namespace probgrasp::eval
