#pragma once
// Private to pairs*.cpp: a uniform grid over the contact positions (counting sort, so each
// cell lists its contacts in ascending index) and the visit of the cells a cone can reach.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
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
    std::vector<uint32_t> start(cells + 1, 0);  // slot range of cell c: [start[c], start[c + 1])
    std::vector<uint32_t> cell_of(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      cell_of[i] = static_cast<uint32_t>(linear(cellOf(pts[i])));
      ++start[cell_of[i] + 1];
    }
    for (size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    items_.resize(pts.size());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < pts.size(); ++i) items_[fill[cell_of[i]]++] = static_cast<uint32_t>(i);
    // The non-empty cells row by row (x ascending within a row of fixed y, z): contacts lie
    // on a surface, so most cells of a cone's box are empty and a row holds few cells.
    const size_t rows = static_cast<size_t>(dims_.y()) * static_cast<size_t>(dims_.z());
    row_start_.assign(rows + 1, 0);
    for (size_t r = 0; r < rows; ++r) {
      row_start_[r] = static_cast<uint32_t>(occupied_.size());
      for (int x = 0; x < dims_.x(); ++x) {
        const size_t c = static_cast<size_t>(x) + size_t(dims_.x()) * r;
        if (start[c] < start[c + 1]) {
          const int y = static_cast<int>(r % size_t(dims_.y())), z = static_cast<int>(r / size_t(dims_.y()));
          const Eigen::Vector3d centre = lo_ + (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * h_;
          occupied_.push_back({centre, x, start[c], start[c + 1], items_[start[c + 1] - 1]});
        }
      }
    }
    row_start_[rows] = static_cast<uint32_t>(occupied_.size());
  }

  double cellSize() const { return h_; }
  /// Radius of the sphere around a cell's centre that holds the whole cell.
  double cellRadius() const { return 0.5 * std::sqrt(3.0) * h_ * (1 + 1e-9); }
  /// The non-empty cells (visitCone passes their index in this list): slot range [begin, end).
  size_t occupiedCells() const { return occupied_.size(); }
  uint32_t cellBegin(size_t o) const { return occupied_[o].begin; }
  uint32_t cellEnd(size_t o) const { return occupied_[o].end; }
  /// Slot k of the cell-ordered list holds point item(k); cells list their points in
  /// ascending index.
  uint32_t item(size_t k) const { return items_[k]; }
  size_t size() const { return items_.size(); }

  /// Calls f(k0, k1) for the slot range [k0, k1) of every cell that may hold a point x
  /// with angle(x - apex, axis) <= alpha and ||x - apex|| <= length (axis unit,
  /// alpha < pi/2). Conservative: each cell's bounding sphere is tested against the cone.
  template <typename F>
  void visitCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double alpha, double length, F&& f) const {
    visitCone(apex, axis, std::cos(alpha), std::sin(alpha), length, std::forward<F>(f));
  }
  /// The same with the half-angle given by its cosine and sine (precomputed per contact);
  /// cells whose points all have an index <= `after` are skipped (pairs a < b).
  template <typename F>
  void visitCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double ca, double sa, double length, F&& f,
                 int64_t after = -1) const {
    if (items_.empty()) return;
    // Box of the cone cut by the sphere: apex plus the extremes of the spherical cap. Along
    // axis i, with th = angle(axis, e_i): the largest extent is cos(max(0, th - alpha)), the
    // smallest -cos(max(0, pi - th - alpha)), written with the angle-sum formula (no acos).
    // A margin far below the cells' size absorbs rounding.
    Eigen::Vector3d bmin, bmax;
    for (int i = 0; i < 3; ++i) {
      const double c = std::clamp(axis[i], -1.0, 1.0), s = std::sqrt(std::max(0.0, 1.0 - c * c));
      const double wmax = c >= ca ? 1.0 : c * ca + s * sa;
      const double wmin = -c >= ca ? -1.0 : c * ca - s * sa;
      bmin[i] = apex[i] + length * std::min(0.0, wmin) - 1e-9;
      bmax[i] = apex[i] + length * std::max(0.0, wmax) + 1e-9;
    }
    const Eigen::Vector3i c0 = cellOf(bmin).cwiseMax(0);
    const Eigen::Vector3i c1 = cellOf(bmax).cwiseMin(dims_ - Eigen::Vector3i::Ones());
    const double rho = cellRadius();
    const double reach2 = (length + rho) * (length + rho), rho2 = rho * rho;
    for (int z = c0.z(); z <= c1.z(); ++z)
      for (int y = c0.y(); y <= c1.y(); ++y) {
        const size_t r = static_cast<size_t>(y) + size_t(dims_.y()) * size_t(z);
        for (uint32_t o = row_start_[r]; o < row_start_[r + 1]; ++o) {
          const Occupied& cell = occupied_[o];
          if (cell.x < c0.x()) continue;
          if (cell.x > c1.x()) break;
          if (int64_t(cell.last_item) <= after) continue;
          const Eigen::Vector3d v = cell.centre - apex;
          const double d2 = v.squaredNorm();
          if (d2 > reach2) continue;  // beyond the length (plus the cell's radius)
          if (d2 > rho2) {
            // In the plane of the axis and v: axial t, radial r. The distance to the cone is
            // r cos(alpha) - t sin(alpha) where the nearest point is on the cone's side,
            // else the distance to the apex (> rho here).
            const double t = axis.dot(v);
            const double rr = std::sqrt(std::max(0.0, d2 - t * t));
            if (t * ca + rr * sa < 0) continue;
            if (rr * ca - t * sa > rho) continue;
          }
          if constexpr (std::is_invocable_v<F, uint32_t, uint32_t, uint32_t, const Eigen::Vector3d&>) {
            f(cell.begin, cell.end, o, v);  // with the cell's index and its centre - apex
          } else {
            f(cell.begin, cell.end);
          }
        }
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
  struct Occupied {
    Eigen::Vector3d centre;
    int x;
    uint32_t begin, end;  ///< slot range
    uint32_t last_item;   ///< the largest point index in the cell (items ascend)
  };
  std::vector<uint32_t> items_;
  std::vector<uint32_t> row_start_;  ///< per row (y, z): its first entry in occupied_
  std::vector<Occupied> occupied_;
};

}  // namespace probgrasp::grasp::detail
