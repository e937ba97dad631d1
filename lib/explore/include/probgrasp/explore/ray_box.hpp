#pragma once
// Thesis Alg 3 (THESIS-NOTES note 10): the two intersections of the ray p + d r_d with an
// axis-aligned box by the slab method, d_min = max(cls), d_max = min(far). A component of
// r_d that is exactly 0 (a ray parallel to a pair of faces) contributes (-inf, +inf) when
// the origin lies between those faces and makes the ray miss otherwise, instead of the
// 0 * inf = NaN the printed 1/r form would give.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace probgrasp::explore {

struct RayInterval {
  double d_min = 0;  ///< first intersection (negative when the origin is inside the box)
  double d_max = 0;  ///< second intersection
  /// The line meets the box (a ray from d = 0 meets it when also d_max >= 0).
  bool hit() const { return d_min <= d_max; }
};

RayInterval intersectRayBox(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                            const Eigen::AlignedBox3d& box);

}  // namespace probgrasp::explore
