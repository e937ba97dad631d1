// Ray casting a fused synth:bin volume (the embedded dataset, Table 3 parameters): time of
// one 640x512 ray cast, and how much of the image it covers. Frames 0-3 are fused with
// `proposed` and `traditional`; the ray cast is taken from frame 1's pose (what ICP does).
// Counters: valid_share = pixels with input depth / all pixels; measured_share = pixels
// whose input depth point lies in measured voxels / valid pixels; hit_share = ray-cast hits
// among those measured pixels; mean_err_voxels = |ray-cast depth - input depth| over hits.
// The cache ($PROBGRASP_CACHE_DIR) is generated on first use (~1.5 s).
#include <cmath>
#include <memory>

#include <benchmark/benchmark.h>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/synth/synth.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

constexpr size_t kFused = 4;

void BM_RaycastSynthBin(benchmark::State& state, Variant v) {
  setThreadCount(1);
  synth::registerDatasetKind();
  const auto seq = io::openDataset("synth:bin");
  const auto noise = sensor::makeNoiseModel("ensenso");
  FusionParams p;
  p.variant = v;
  p.voxel_size_m = 0.0005;
  p.truncation_m = 0.0015;
  p.min_depth_m = 0.1;
  p.max_depth_m = 2.0;
  p.allocation = "sparse";
  p.bounds = autoBounds(*seq, p, 0, kFused);
  auto integ = makeIntegrator(p, *noise);
  for (size_t i = 0; i < kFused; ++i) integ->integrate(seq->frame(i), seq->intrinsics());
  const Intrinsics& k = seq->intrinsics();
  const DepthFrame f = seq->frame(1);
  RaycastResult r;
  for (auto _ : state) {
    r = raycast(integ->volume(), k, f.T_W_C);
    benchmark::DoNotOptimize(r.depth.data());
  }
  size_t valid = 0, measured = 0, hit = 0;
  double err = 0;
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const double z = f.depth(x, y);
      if (!(z > 0)) continue;
      ++valid;
      const Eigen::Vector3d P = f.T_W_C * Eigen::Vector3d((x - k.cx) / k.fx * z, (y - k.cy) / k.fy * z, z);
      if (!integ->volume().distance(P)) continue;
      ++measured;
      if (r.depth(x, y) > 0) {
        ++hit;
        err += std::abs(r.depth(x, y) - z);
      }
    }
  const double all = double(k.width) * k.height;
  state.counters["all_hits_share"] = double(r.hits) / all;
  state.counters["valid_share"] = double(valid) / all;
  state.counters["measured_share"] = valid ? double(measured) / double(valid) : 0.0;
  state.counters["hit_share"] = measured ? double(hit) / double(measured) : 0.0;
  state.counters["mean_err_voxels"] = hit ? err / double(hit) / p.voxel_size_m : 0.0;
  state.counters["MB"] = double(integ->memoryBytes()) / 1e6;
}

}  // namespace

BENCHMARK_CAPTURE(BM_RaycastSynthBin, proposed, Variant::Proposed)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_RaycastSynthBin, traditional, Variant::Traditional)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
