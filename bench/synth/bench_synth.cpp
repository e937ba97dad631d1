// synth:bin generation cost: noise application per frame, the Bullet drop, and a whole
// scene. Run single-threaded for stable numbers: bench_synth --benchmark_filter=... (the
// 2-core build machine is shared; see BUILD-NOTES.md).
#include <benchmark/benchmark.h>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/sensor/depth_noise.hpp"
#include "probgrasp/synth/bin_scene.hpp"

using namespace probgrasp;
using namespace probgrasp::synth;

namespace {

struct BinView {
  BinSceneParams p;
  BinLayout layout;
  std::vector<CameraView> cams;
  std::unique_ptr<geometry::Renderer> renderer;
  RenderedView view;

  explicit BinView(bool full_res) {
    p.full_resolution = full_res;
    layout = makeBinLayout(p);
    cams = makeBinCameraViews(p, layout.look_at);
    renderer = std::make_unique<geometry::Renderer>();
    for (const auto& f : layout.scene.fixtures) renderer->add({f.mesh.get(), f.T_W_O, -1, 0});
    for (const auto& o : layout.scene.objects) renderer->add({o.mesh.get(), o.T_W_O, o.id, 3});
    renderer->build();
    view = renderer->render(p.intrinsics(), cams[0].T_W_C);
  }
};

void BM_ApplyDepthNoise(benchmark::State& state) {
  setThreadCount(1);
  static BinView half(false), full(true);
  const BinView& b = state.range(0) ? full : half;
  const auto model = sensor::makeNoiseModel("ensenso");
  std::uint64_t stream = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(sensor::applyDepthNoise(b.view, b.p.intrinsics(), *model, b.p.noise, 1, stream++));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(b.view.depth.size()));
  state.SetLabel(state.range(0) ? "1280x1024 pixels" : "640x512 pixels");
}
BENCHMARK(BM_ApplyDepthNoise)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RenderBinView(benchmark::State& state) {
  setThreadCount(1);
  static BinView half(false);
  for (auto _ : state) benchmark::DoNotOptimize(half.renderer->render(half.p.intrinsics(), half.cams[1].T_W_C));
  state.SetLabel("640x512, " + std::to_string(half.renderer->triangleCount()) + " triangles");
}
BENCHMARK(BM_RenderBinView)->Unit(benchmark::kMillisecond);

void BM_BinLayoutBullet(benchmark::State& state) {
  setThreadCount(1);
  BinSceneParams p;
  p.fill = state.range(0) ? Fill::Full : Fill::Low;
  for (auto _ : state) benchmark::DoNotOptimize(makeBinLayout(p));
  state.SetLabel(state.range(0) ? "full (60 parts)" : "low (12 parts)");
}
BENCHMARK(BM_BinLayoutBullet)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_GenerateBinScene(benchmark::State& state) {
  setThreadCount(1);
  BinSceneParams p;
  p.fill = state.range(0) ? Fill::Full : Fill::Low;
  for (auto _ : state) benchmark::DoNotOptimize(generateBinScene(p));
  state.SetLabel(state.range(0) ? "full, 16 views, 640x512" : "low, 10 views, 640x512");
}
BENCHMARK(BM_GenerateBinScene)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
