// Ray casting a fused synth:bin volume (the embedded dataset, Table 3 parameters): time of
// one 640x512 ray cast, and how much of the image it covers. Frames 0-3 are fused with
// `proposed` and `traditional`; the ray cast is taken from frame 1's pose (what ICP does).
// Counters: valid_share = pixels with input depth / all pixels; measured_share = pixels
// whose input depth point lies in measured voxels / valid pixels; hit_share = ray-cast hits
// among those measured pixels; mean_err_voxels = |ray-cast depth - input depth| over hits.
// Diagnostics (issue 3, why traditional hits fewer of its measured pixels): median and
// signed median error (cast - input, + = cast deeper) and p90 [voxels]; hits_3vox_front /
// _behind = share of hits more than 3 voxels in front of / behind the input depth; misses
// classified by a plain march of TsdfVolume::distance within +-20 voxels of the input depth
// (miss_all_pos: only + samples there - the point lies in space fused as free);
// gt_median_err_hit = |cast - sprayed ground truth (gt=1) depth|; in_gt_median_hit / _miss
// = |input - sprayed depth| at hit / missed pixels (how far the input itself is off);
// w3_* = the cast with min_weight 2.5 (the W >= 3 extraction threshold of note 6).
// The cache ($PROBGRASP_CACHE_DIR) is generated on first use (~1.5 s).
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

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
  const DepthFrame g = io::openDataset("synth:bin?gt=1")->frame(1);  // sprayed ground truth
  RaycastResult r;
  for (auto _ : state) {
    r = raycast(integ->volume(), k, f.T_W_C);
    benchmark::DoNotOptimize(r.depth.data());
  }
  size_t valid = 0, measured = 0, hit = 0;
  double err = 0;
  std::vector<double> abs_err, signed_err, gt_err_hit, input_gt_hit, input_gt_miss;
  // Misses classified by a plain march through TsdfVolume::distance (0.5 voxel steps).
  size_t miss_no_valid = 0, miss_first_negative = 0, miss_all_positive = 0, miss_other = 0;
  const double vs = p.voxel_size_m;
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const double z = f.depth(x, y);
      if (!(z > 0)) continue;
      ++valid;
      const Eigen::Vector3d dC((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d P = f.T_W_C * Eigen::Vector3d(dC * z);
      if (!integ->volume().distance(P)) continue;
      ++measured;
      if (r.depth(x, y) > 0) {
        ++hit;
        err += std::abs(r.depth(x, y) - z);
        abs_err.push_back(std::abs(r.depth(x, y) - z) / vs);
        signed_err.push_back((r.depth(x, y) - z) / vs);
        if (g.depth(x, y) > 0) {
          gt_err_hit.push_back(std::abs(r.depth(x, y) - g.depth(x, y)) / vs);
          input_gt_hit.push_back(std::abs(z - g.depth(x, y)) / vs);
        }
        continue;
      }
      const Eigen::Vector3d d = f.T_W_C.linear() * dC;
      const double step = 0.5 * vs / d.norm();
      bool any = false, first_neg = false, any_neg = false;
      for (double s = z - 20 * vs; s < z + 20 * vs; s += step) {
        const auto m = integ->volume().distance(f.T_W_C.translation() + s * d);
        if (!m) continue;
        if (!any) first_neg = *m < 0;
        any = true;
        any_neg |= *m < 0;
      }
      if (g.depth(x, y) > 0) input_gt_miss.push_back(std::abs(z - g.depth(x, y)) / vs);
      if (!any)
        ++miss_no_valid;
      else if (first_neg)
        ++miss_first_negative;
      else if (!any_neg)
        ++miss_all_positive;
      else
        ++miss_other;
    }
  auto median = [](std::vector<double> e) {
    if (e.empty()) return 0.0;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  state.counters["median_err_voxels"] = median(abs_err);
  state.counters["median_signed_err_voxels"] = median(signed_err);
  state.counters["gt_median_err_hit"] = median(gt_err_hit);
  {
    std::vector<double> e = signed_err;
    std::sort(e.begin(), e.end());
    size_t far_front = 0, far_behind = 0;
    for (double x : e) far_front += x<-3, far_behind += x> 3;
    state.counters["p90_abs_err"] = [&] {
      std::vector<double> a = abs_err;
      std::sort(a.begin(), a.end());
      return a.empty() ? 0.0 : a[a.size() * 9 / 10];
    }();
    state.counters["hits_3vox_front"] = e.empty() ? 0.0 : double(far_front) / double(e.size());
    state.counters["hits_3vox_behind"] = e.empty() ? 0.0 : double(far_behind) / double(e.size());
  }
  {
    // The cast at the extraction threshold of the weighted-average variants (W >= 3, note 6).
    RaycastParams rp;
    rp.min_weight = 2.5;
    const RaycastResult r3 = raycast(integ->volume(), k, f.T_W_C, rp);
    size_t h3 = 0;
    std::vector<double> e3;
    for (int y = 0; y < k.height; ++y)
      for (int x = 0; x < k.width; ++x) {
        const double z = f.depth(x, y);
        if (!(z > 0) || !(r3.depth(x, y) > 0)) continue;
        const Eigen::Vector3d P = f.T_W_C * Eigen::Vector3d((x - k.cx) / k.fx * z, (y - k.cy) / k.fy * z, z);
        if (!integ->volume().distance(P)) continue;
        ++h3;
        e3.push_back(std::abs(r3.depth(x, y) - z) / vs);
      }
    state.counters["w3_hit_share"] = measured ? double(h3) / double(measured) : 0.0;
    state.counters["w3_median_err"] = median(e3);
  }
  state.counters["in_gt_median_hit"] = median(input_gt_hit);
  state.counters["in_gt_median_miss"] = median(input_gt_miss);
  const double nm = double(measured - hit);
  state.counters["miss_no_valid"] = nm > 0 ? double(miss_no_valid) / nm : 0.0;
  state.counters["miss_first_neg"] = nm > 0 ? double(miss_first_negative) / nm : 0.0;
  state.counters["miss_all_pos"] = nm > 0 ? double(miss_all_positive) / nm : 0.0;
  state.counters["miss_other"] = nm > 0 ? double(miss_other) / nm : 0.0;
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
