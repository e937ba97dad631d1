// Tracking a hand-held sweep without poses (issue 18): synth:bin?path=handheld (30 Hz, D435
// noise, 640x512), fused with `traditional` at 5 mm voxels while FrameTracker estimates
// each pose from the volume so far (the dataset's exact poses are hidden from it and used
// as the ground truth). Counters: ATE RMSE [mm] after the Horn/Umeyama alignment, RPE
// (1 frame) translation [mm] and rotation [deg] (TUM benchmark definitions,
// fusion/trajectory_error.hpp), lost frames, and the per-frame tracking time (3 ray casts
// + ICP, one thread): median and 90th percentile [ms]. The time of one benchmark iteration
// is the whole sequence (load + track + integrate).
#include <algorithm>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/tracking.hpp"
#include "probgrasp/fusion/trajectory_error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/synth/synth.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

void BM_TrackHandheld(benchmark::State& state, const std::string& spec) {
  setThreadCount(1);
  synth::registerDatasetKind();
  const auto seq = io::openDataset(spec);
  const auto noise = sensor::makeNoiseModel("d435");
  FusionParams p;
  p.variant = Variant::Traditional;
  p.voxel_size_m = 0.005;
  p.truncation_m = 0.02;
  p.min_depth_m = 0.1;
  p.max_depth_m = 2.0;
  p.allocation = "sparse";
  std::vector<TrackedFrame> frames;
  for (auto _ : state) {
    FusionResult r = fuseSequenceTracked(*seq, p, *noise, TrackerParams{}, /*reported_poses=*/false, frames);
    benchmark::DoNotOptimize(r.frames_fused);
  }
  std::vector<Transform> gt, est;
  std::vector<double> ms;
  size_t lost = 0;
  for (const auto& f : frames) {
    if (!f.tracked) {
      ++lost;
      continue;
    }
    gt.push_back(seq->frame(static_cast<size_t>(f.frame)).T_W_C);
    est.push_back(f.T_W_C);
    if (f.status == "ok") ms.push_back(f.time_ms);
  }
  state.counters["lost"] = static_cast<double>(lost);
  if (gt.size() < 3) {
    state.SkipWithError("fewer than 3 tracked frames");
    return;
  }
  const TrajectoryError e = trajectoryError(gt, est);
  state.counters["frames"] = static_cast<double>(frames.size());
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["ate_rmse_mm"] = e.ate_rmse_m * 1e3;
  state.counters["rpe_t_mm"] = e.rpe_translation_rmse_m * 1e3;
  state.counters["rpe_r_deg"] = e.rpe_rotation_rmse_rad * 180 / 3.14159265358979323846;
  state.counters["track_ms_median"] = percentile(ms, 0.5);
  state.counters["track_ms_p90"] = percentile(ms, 0.9);
}

BENCHMARK_CAPTURE(BM_TrackHandheld, walk_0p5mps,
                  std::string("synth:bin?fill=low&path=handheld&sensor=d435&speed_mps=0.5"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, walk_1p0mps,
                  std::string("synth:bin?fill=low&path=handheld&sensor=d435&speed_mps=1"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
