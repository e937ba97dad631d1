// Renderer throughput on a bin scene: a bin and 40 procedural parts, ~100k triangles.
// Arguments: resolution (0 = 640x480, 1 = 1280x1024), threads (1 or 0 = all cores),
// ray mode (0 = rtcIntersect1, 1/2/3 = packets of 4/8/16). Output buffers are reused
// (Renderer::renderInto) except in BM_RenderFreshImages. BM_Render also reports the
// thread CPU time of its fastest and its median frame (frame_cpu_ms_min / _median).
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <vector>

#include "bench_scene.hpp"
#include "probgrasp/core/parallel.hpp"

namespace {

using probgrasp::Intrinsics;
using probgrasp::Transform;
using namespace probgrasp::geometry;

using bench::binScene;

double threadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

Intrinsics camera(int resolution) { return bench::benchCamera(resolution); }
Transform cameraPose() { return bench::lookAtBin(); }

void BM_Render(benchmark::State& state) {
  const int resolution = static_cast<int>(state.range(0));
  probgrasp::setThreadCount(static_cast<int>(state.range(1)));
  Renderer r;
  r.setRayMode(static_cast<Renderer::RayMode>(state.range(2)));
  for (const auto& m : binScene().placed) r.add(m);
  r.build();
  const Intrinsics k = camera(resolution);
  const Transform T_W_C = cameraPose();
  probgrasp::RenderedView view;
  std::vector<double> frame_ms;  // CPU time of this thread per frame
  for (auto _ : state) {
    const double t0 = threadCpuMs();
    r.renderInto(k, T_W_C, view);  // buffers reused after the first frame
    frame_ms.push_back(threadCpuMs() - t0);
    benchmark::DoNotOptimize(view.depth.data());
  }
  // On a shared machine the fastest frames are the least disturbed by other processes.
  std::sort(frame_ms.begin(), frame_ms.end());
  state.counters["frame_cpu_ms_min"] = frame_ms.front();
  state.counters["frame_cpu_ms_median"] = frame_ms[frame_ms.size() / 2];
  size_t hits = 0;
  for (float z : view.depth.pixels()) hits += z > 0;
  const double rays = static_cast<double>(k.width) * k.height;
  state.counters["rays_per_s"] = benchmark::Counter(rays * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(r.triangleCount());
  state.counters["hit_fraction"] = hits / rays;
  state.counters["threads"] = probgrasp::threadCount();
  probgrasp::setThreadCount(0);
}

/// render() with fresh output images every frame (includes allocation and page faults).
void BM_RenderFreshImages(benchmark::State& state) {
  probgrasp::setThreadCount(1);
  Renderer r;
  for (const auto& m : binScene().placed) r.add(m);
  r.build();
  const Intrinsics k = camera(0);
  const Transform T_W_C = cameraPose();
  for (auto _ : state) {
    const auto view = r.render(k, T_W_C);
    benchmark::DoNotOptimize(view.depth.data());
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(k.width) * k.height * state.iterations(), benchmark::Counter::kIsRate);
  probgrasp::setThreadCount(0);
}

void BM_Build(benchmark::State& state) {
  probgrasp::setThreadCount(static_cast<int>(state.range(0)));
  size_t triangles = 0;
  for (auto _ : state) {
    Renderer r;
    for (const auto& m : binScene().placed) r.add(m);
    r.build();
    triangles = r.triangleCount();
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  probgrasp::setThreadCount(0);
}

}  // namespace

BENCHMARK(BM_Render)
    ->ArgNames({"res", "threads", "mode"})
    ->ArgsProduct({{0, 1}, {1, 0}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RenderFreshImages)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Build)->ArgNames({"threads"})->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
