#pragma once
// Private to pairs*.cpp: a uniform grid over the contact positions (counting sort, so each
// cell lists its contacts in ascending index) and the visit of the cells a cone can reach.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace probgrasp::grasp::detail {

class PairGrid {
 public:
  /// Cells of about `cell_m`, enlarged when the grid would hold far more cells than points.
  PairGrid(const std::vector<Eigen::Vector3d>& pts, double cell_m) {
    if (pts.empty()) return;
    lo_ = pts[0];
    Eigen::Vector3d hi = pts[0];
    for (const auto& p : pts) {
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    h_ = cell_m > 0 ? cell_m : 1.0;
    const double cap = 8.0 * double(pts.size()) + 4096.0;
    for (;;) {
      const Eigen::Vector3d n = ((hi - lo_) / h_).array().floor() + 1.0;
      if (n.prod() <= cap) {
        dims_ = n.cast<int>();
        break;
      }
      h_ *= 1.5;
    }
    const size_t cells = static_cast<size_t>(dims_.prod());
    start_.assign(cells + 1, 0);
    std::vector<uint32_t> cell_of(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      cell_of[i] = static_cast<uint32_t>(linear(cellOf(pts[i])));
      ++start_[cell_of[i] + 1];
    }
    for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    items_.resize(pts.size());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < pts.size(); ++i) items_[fill[cell_of[i]]++] = static_cast<uint32_t>(i);
  }

  double cellSize() const { return h_; }
  /// Slot k of the cell-ordered list holds point item(k); cells list their points in
  /// ascending index.
  uint32_t item(size_t k) const { return items_[k]; }
  size_t size() const { return items_.size(); }

  /// Calls f(k0, k1) for the slot range [k0, k1) of every cell that may hold a point x
  /// with angle(x - apex, axis) <= alpha and ||x - apex|| <= length (axis unit,
  /// alpha < pi/2). Conservative: each cell's bounding sphere is tested against the cone.
  template <typename F>
  void visitCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double alpha, double length, F&& f) const {
    if (items_.empty()) return;
    // Exact box of the cone cut by the sphere: apex plus the extremes of the spherical cap.
    Eigen::Vector3d bmin, bmax;
    for (int i = 0; i < 3; ++i) {
      const double th = std::acos(std::clamp(axis[i], -1.0, 1.0));
      const double wmax = std::cos(std::max(0.0, th - alpha));
      const double wmin = -std::cos(std::max(0.0, (3.14159265358979323846 - th) - alpha));
      bmin[i] = apex[i] + length * std::min(0.0, wmin);
      bmax[i] = apex[i] + length * std::max(0.0, wmax);
    }
    const Eigen::Vector3i c0 = cellOf(bmin).cwiseMax(0);
    const Eigen::Vector3i c1 = cellOf(bmax).cwiseMin(dims_ - Eigen::Vector3i::Ones());
    const double rho = 0.5 * std::sqrt(3.0) * h_ * (1 + 1e-9);
    const double reach2 = (length + rho) * (length + rho), rho2 = rho * rho;
    const double ca = std::cos(alpha), sa = std::sin(alpha);
    for (int z = c0.z(); z <= c1.z(); ++z)
      for (int y = c0.y(); y <= c1.y(); ++y)
        for (int x = c0.x(); x <= c1.x(); ++x) {
          // Most cells of the box are empty (contacts lie on a surface): test that first.
          const size_t c = linear({x, y, z});
          if (!(start_[c] < start_[c + 1])) continue;
          const Eigen::Vector3d centre = lo_ + (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * h_;
          const Eigen::Vector3d v = centre - apex;
          const double d2 = v.squaredNorm();
          if (d2 > reach2) continue;  // beyond the length (plus the cell's radius)
          if (d2 > rho2) {
            // In the plane of the axis and v: axial t, radial r. The distance to the cone is
            // r cos(alpha) - t sin(alpha) where the nearest point is on the cone's side,
            // else the distance to the apex (> rho here).
            const double t = axis.dot(v);
            const double r = std::sqrt(std::max(0.0, d2 - t * t));
            if (t * ca + r * sa < 0) continue;
            if (r * ca - t * sa > rho) continue;
          }
          f(start_[c], start_[c + 1]);
        }
  }

 private:
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d g = ((p - lo_) / h_).array().floor();
    // Clamp in double before the cast: far-away box corners must not overflow int.
    return g.cwiseMax(-1.0).cwiseMin(dims_.cast<double>()).cast<int>();
  }
  size_t linear(const Eigen::Vector3i& c) const {
    return static_cast<size_t>(c.x()) + size_t(dims_.x()) * (size_t(c.y()) + size_t(dims_.y()) * size_t(c.z()));
  }
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero();
  double h_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<uint32_t> start_;
  std::vector<uint32_t> items_;
};

}  // namespace probgrasp::grasp::detail
