// The angle of incidence estimated from the depth image (note 4: theta from local
// normals) against the analytic angle of a tilted plane, with and without depth noise.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "frame_prep.hpp"
#include "probgrasp/core/camera_model.hpp"
#include "probgrasp/core/random.hpp"

using namespace probgrasp;

namespace {
// Plane through (0, 0, z0) with normal n (camera frame): depth of the ray through (u, v).
std::vector<float> planeDepth(const Intrinsics& k, double z0, const Eigen::Vector3d& n, double noise_m, Rng& rng) {
  std::vector<float> depth(static_cast<size_t>(k.width) * k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d r = backproject(u, v, 1.0, k);  // z = 1 ray
      const double z = n.dot(Eigen::Vector3d(0, 0, z0)) / n.dot(r);
      depth[static_cast<size_t>(v) * k.width + u] = static_cast<float>(z + noise_m * standardNormal(rng));
    }
  return depth;
}

double medianAbsError(const std::vector<float>& depth, const Intrinsics& k, const Eigen::Vector3d& n, int radius) {
  std::vector<double> errors;
  for (int v = 10; v < k.height - 10; v += 3)
    for (int u = 10; u < k.width - 10; u += 3) {
      const double est = fusion::detail::incidenceAngle(depth.data(), k, {u, v}, {radius, 0.05});
      const Eigen::Vector3d ray = backproject(u, v, 1.0, k).normalized();
      const double truth = std::acos(std::abs(ray.dot(n)));
      errors.push_back(std::abs(est - truth));
    }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}
}  // namespace

TEST(IncidenceEstimate, ExactOnNoiseFreePlaneForAnyRadius) {
  const Intrinsics k{160, 128, 270.8, 270.8, 80, 64, 3.125e-5};
  const Eigen::Vector3d n = Eigen::Vector3d(std::sin(0.7), 0.2, -std::cos(0.7)).normalized();
  Rng rng = makeRng(1);
  const auto depth = planeDepth(k, 0.5, n, 0.0, rng);
  for (int r : {1, 3, 5}) EXPECT_LT(medianAbsError(depth, k, n, r), 1e-4) << "radius " << r;
}

TEST(IncidenceEstimate, WindowTamesEnsensoLevelNoise) {
  // ROBI-like footprint: 0.5 m / 1083 px = 0.46 mm per pixel; sigma 0.23 mm (Ensenso at 0.5 m).
  const Intrinsics k{200, 160, 1083.1, 1083.1, 100, 80, 3.125e-5};
  const Eigen::Vector3d n = Eigen::Vector3d(std::sin(0.7), 0.0, -std::cos(0.7));  // 40 deg tilt
  Rng rng = makeRng(2);
  const auto depth = planeDepth(k, 0.5, n, 0.00023, rng);
  const double err1 = medianAbsError(depth, k, n, 1);
  const double err3 = medianAbsError(depth, k, n, 3);
  std::printf("median |theta error|: r=1 %.4f rad, r=3 %.4f rad\n", err1, err3);
  EXPECT_GT(err1, 0.1);         // +-1 px differences: about 0.13 rad off here
  EXPECT_LT(err3, 0.5 * err1);  // the window helps at least 2x
  EXPECT_LT(err3, 0.06);        // and lands within ~3.5 deg
}
