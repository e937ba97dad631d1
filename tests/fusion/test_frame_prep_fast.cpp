// prepareFrame computes the incidence angle of a whole image with row kernels over SIMD
// lanes (scalar, SSE2, AVX2: one body); on every lane type the CPU has it must give, pixel
// for pixel, exactly what the per-pixel definition incidenceAngle() gives (same sums in the
// same order), on an image with noise, holes, depth discontinuities and borders.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "analytic_scenes.hpp"
#include "frame_prep.hpp"
#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;

TEST(FramePrepFast, SigmaOfEveryPixelEqualsThePerPixelDefinition) {
  const Intrinsics k = scenes::smallIntrinsics(97, 61, 90);  // odd sizes: ragged borders
  const Eigen::Vector3d c(0.01, -0.005, 0.3);
  DepthFrame f = scenes::makeFrame(k, Transform::Identity(), [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    const auto s = scenes::sphereHit(c, 0.06)(o, d);
    return s ? s : scenes::planeHit(Eigen::Vector3d(0.3, 0.1, -1).normalized(), -0.36)(o, d);
  });
  Rng rng = makeRng(5);
  size_t holes = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      float& z = f.depth(u, v);
      z += static_cast<float>(0.0004 * standardNormal(rng));
      if ((u * 7 + v * 13) % 29 == 0) z = 0.f, ++holes;  // scattered holes
    }
  const sensor::EnsensoModel noise;
  const double xi = 0.0015, max_inc = 85.0 * M_PI / 180.0, jump = 0.05;
  for (int level = 0; level <= static_cast<int>(cpuSimdLevel()); ++level)
    for (int radius : {1, 3, 5}) {
      SCOPED_TRACE(simdLevelName(static_cast<SimdLevel>(level)));
      setSimdLevelCap(static_cast<SimdLevel>(level));
      fusion::detail::FramePrepParams p;
      p.min_depth_m = 0.1;
      p.max_depth_m = 2.0;
      p.noise = &noise;
      p.truncation_m = xi;
      p.max_incidence_rad = max_inc;
      p.normal = {radius, jump};
      const auto pf = fusion::detail::prepareFrame(f, k, p);
      setSimdLevelCap(cpuSimdLevel());
      size_t accepted = 0;
      for (int v = 0; v < k.height; ++v)
        for (int u = 0; u < k.width; ++u) {
          const size_t i = static_cast<size_t>(v) * k.width + u;
          float expect = std::numeric_limits<float>::quiet_NaN();
          if (pf.depth[i] > 0) {
            const double theta = fusion::detail::incidenceAngle(pf.depth.data(), k, {u, v}, p.normal);
            if (theta >= 0 && theta <= max_inc) {
              const double s = noise.sigma(pf.depth[i], theta) / xi;
              expect = static_cast<float>(s * s);
            }
          }
          if (std::isnan(expect)) {
            EXPECT_TRUE(std::isnan(pf.sigma_sq[i])) << u << "," << v << " r=" << radius;
          } else {
            ++accepted;
            EXPECT_EQ(pf.sigma_sq[i], expect) << u << "," << v << " r=" << radius;
          }
        }
      EXPECT_GT(accepted, size_t(k.width * k.height) / 2);
    }
  EXPECT_GT(holes, 100u);
}
