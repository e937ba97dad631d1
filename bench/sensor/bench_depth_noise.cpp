// The D435 noise application of the sim loop (lib/sensor applyDepthNoise): the start view
// of `probgrasp sim --setup single` (seeds 1..4) at 320x240 and 640x480, the Ahn model and
// synth's tabletop noise table (Gaussian, mixed pixels, quantisation), as loop.cpp uses
// them. One TBB thread; CPU time per frame.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "probgrasp/core/look_at.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/sensor/depth_noise.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/sim/loop.hpp"
#include "probgrasp/sim/scene.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"

using namespace probgrasp;

namespace {

struct StartViews {
  Intrinsics k;
  std::vector<RenderedView> views;
  explicit StartViews(int width) {
    sim::LoopParams lp;
    lp.width_px = width;
    lp.height_px = width * 3 / 4;
    k = lp.intrinsics();
    for (std::uint64_t i = 0; i < 4; ++i) {
      const sim::SimScene s = sim::makeSimScene(sim::Setup::Single, deriveSeed(1, i), sim::SceneParams{});
      geometry::Renderer r;
      const TriangleMesh table = s.tableMesh();
      r.add({&table, Transform::Identity(), -1, 0});
      for (const sim::SimObject& o : s.objects) r.add({o.mesh.get(), o.T_W_O, o.id, 1});
      r.build();
      views.push_back(r.render(k, lookAt(s.T_W_camera_start.translation(), s.targetObject().worldBounds().center()),
                               lp.max_render_depth_m));
    }
  }
};

const StartViews& startViews(int width) {
  static StartViews qvga(320), vga(640);
  return width == 320 ? qvga : vga;
}

void BM_SimFrameNoise(benchmark::State& state) {
  setThreadCount(1);
  const StartViews& v = startViews(static_cast<int>(state.range(0)));
  const sensor::AhnD435Model model;
  const sensor::DepthNoiseParams noise = synth::TabletopParams::defaultNoise();
  std::uint64_t frame = 0;
  for (auto _ : state) {
    const RenderedView& view = v.views[frame % v.views.size()];
    benchmark::DoNotOptimize(sensor::applyDepthNoise(view, v.k, model, noise, 1, frame++));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * v.k.width * v.k.height);
}
BENCHMARK(BM_SimFrameNoise)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
