// Thesis Alg 3 with THESIS-NOTES note 10 (max of cls, min of far, top = (s_x, s_y, s_z)).
#include "probgrasp/explore/ray_box.hpp"

#include <algorithm>
#include <limits>

namespace probgrasp::explore {

RayInterval intersectRayBox(const Eigen::Vector3d& p, const Eigen::Vector3d& r, const Eigen::AlignedBox3d& box) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  RayInterval out{-kInf, kInf};
  for (int a = 0; a < 3; ++a) {
    if (r[a] == 0.0) {
      // Parallel to the two faces of this axis: inside the slab for every d, or never.
      if (p[a] < box.min()[a] || p[a] > box.max()[a]) return {kInf, -kInf};
      continue;
    }
    const double inv = 1.0 / r[a];
    const double bot = inv * (box.min()[a] - p[a]), top = inv * (box.max()[a] - p[a]);
    out.d_min = std::max(out.d_min, std::min(bot, top));  // furthest close intersection
    out.d_max = std::min(out.d_max, std::max(bot, top));  // closest far intersection
  }
  return out;
}

}  // namespace probgrasp::explore
