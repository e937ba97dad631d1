#pragma once
// Bench scenes fused like the thesis's input (Table 9, note 18): a static camera at each of
// 16 views (two rings of 8 around the object) delivers `frames_per_view` frames at sensor
// rate, all fused with the proposed variant at the simulation settings. Each frame either
// repeats the exact depth (noise-free) or draws its own D435 noise
// (sensor::applyDepthNoise, Gaussian sigma(z, theta), edge smearing, the stereo confidence
// cut max_sigma_m = 0.02 m that the lead uses for synth:tabletop; no material table).
// Repeated observations are what lets 1/W fall far enough for P_fc to pass P_thr = 0.85.
#include <cstdint>
#include <vector>

#include "planner_test_scenes.hpp"
#include "probgrasp/core/rendered_view.hpp"
#include "probgrasp/sensor/depth_noise.hpp"

namespace probgrasp::grasp_bench {

struct SensorRateOptions {
  int views_per_ring = 8;
  std::vector<double> elevations_deg = {25, 55};
  int frames_per_view = 30;
  bool noisy = false;
  std::uint64_t seed = 7;
};

inline grasp_test::FusedScene fuseAtSensorRate(const TriangleMesh& object, const Transform& T_W_O,
                                               const SensorRateOptions& o) {
  geometry::Renderer r;
  grasp_test::addTableAndObject(r, object, T_W_O);
  const Intrinsics k = grasp_test::sceneIntrinsics();
  grasp_test::FusedScene s;
  s.params = grasp_test::simulationParams();
  const auto noise = sensor::makeNoiseModel(s.params.sensor);
  s.integrator = fusion::makeIntegrator(s.params, *noise);
  sensor::DepthNoiseParams np;
  np.material_noise = false;  // one plain material: the D435 model's own sigma only
  np.max_sigma_m = 0.02;
  RenderedView view;
  int index = 0;
  for (double elevation : o.elevations_deg)
    for (int v = 0; v < o.views_per_ring; ++v) {
      const Transform T_W_C = grasp_test::ringCamera(elevation * M_PI / 180, 2 * M_PI * v / o.views_per_ring);
      r.renderInto(k, T_W_C, view, 2.0);
      for (int j = 0; j < o.frames_per_view; ++j) {
        DepthFrame f;
        f.index = index;
        f.T_W_C = T_W_C;
        f.depth = o.noisy ? sensor::applyDepthNoise(view, k, *noise, np, o.seed, static_cast<std::uint64_t>(index))
                          : view.depth;
        s.integrator->integrate(f, k);
        ++index;
      }
    }
  s.params = s.integrator->params();
  return s;
}

}  // namespace probgrasp::grasp_bench
