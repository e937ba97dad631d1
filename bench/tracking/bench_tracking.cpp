// Tracking a hand-held sweep without poses (issue 18): synth:bin?path=handheld (30 Hz,
// 640x512, 120 frames = 4 s) with D435 noise and noise-free (gt=1 of bin_noisefree.yaml),
// fused with `traditional` at 5 mm voxels while FrameTracker estimates each pose from the
// volume so far (poses=none hides the dataset's poses; they are the ground truth).
// Counters: ATE RMSE [mm] after the Horn/Umeyama alignment and RPE (1 frame) translation
// [mm] / rotation [deg] (TUM benchmark definitions, fusion/trajectory_error.hpp); the scene
// error [mm]: mean over frames of |T_est^-1 x - T_gt^-1 x| at the bin's corners (where the
// scene lands in each camera, after the same alignment); lost frames; the per-frame
// tracking cost (3 ray casts + ICP, one thread) as thread CPU time and wall time, median
// and 95th percentile [ms], and the ray cast's share of the CPU time (median). One
// benchmark iteration is the whole sequence. Rows: D435 noise and noise-free at 0.5 and
// 1 m/s, seeds 1 and 2 (the scene and the hand shake).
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
  const auto seq = io::openDataset(spec + "&poses=none");
  const auto truth = io::openDataset(spec);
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
  std::vector<double> cpu, cast, wall;
  size_t lost = 0;
  for (const auto& f : frames) {
    if (!f.tracked) {
      ++lost;
      continue;
    }
    gt.push_back(truth->frame(static_cast<size_t>(f.frame)).T_W_C);
    est.push_back(f.T_W_C);
    if (f.status == "ok") cpu.push_back(f.cpu_ms), cast.push_back(f.cast_cpu_ms), wall.push_back(f.time_ms);
  }
  state.counters["frames"] = static_cast<double>(frames.size());
  state.counters["lost"] = static_cast<double>(lost);
  if (gt.size() < 3) {
    state.SkipWithError("fewer than 3 tracked frames");
    return;
  }
  const TrajectoryError e = trajectoryError(gt, est);
  const Eigen::AlignedBox3d bin(Eigen::Vector3d(-0.1, -0.075, 0), Eigen::Vector3d(0.1, 0.075, 0.05));
  double scene = 0;
  for (size_t i = 0; i < gt.size(); ++i)
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d x = bin.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      scene += ((e.alignment * est[i]).inverse() * x - gt[i].inverse() * x).norm();
    }
  state.counters["ate_rmse_mm"] = e.ate_rmse_m * 1e3;
  state.counters["rpe_t_mm"] = e.rpe_translation_rmse_m * 1e3;
  state.counters["rpe_r_deg"] = e.rpe_rotation_rmse_rad * 180 / 3.14159265358979323846;
  state.counters["scene_err_mm"] = scene / (8.0 * gt.size()) * 1e3;
  state.counters["cpu_ms_median"] = percentile(cpu, 0.5);
  state.counters["cpu_ms_p95"] = percentile(cpu, 0.95);
  state.counters["cast_cpu_ms_median"] = percentile(cast, 0.5);
  state.counters["wall_ms_median"] = percentile(wall, 0.5);
}

const std::string kNoiseFree = std::string("synth:bin?config=") + PROBGRASP_BENCH_DIR + "/bin_noisefree.yaml";
const std::string kPath = "fill=low&path=handheld&sensor=d435&views=120";

BENCHMARK_CAPTURE(BM_TrackHandheld, d435_walk_0p5mps_seed1, "synth:bin?" + kPath + "&speed_mps=0.5")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, noisefree_walk_0p5mps_seed1, kNoiseFree + "&" + kPath + "&speed_mps=0.5&gt=1")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, d435_walk_1p0mps_seed1, "synth:bin?" + kPath + "&speed_mps=1")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, noisefree_walk_1p0mps_seed1, kNoiseFree + "&" + kPath + "&speed_mps=1&gt=1")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, d435_walk_0p5mps_seed2, "synth:bin?" + kPath + "&speed_mps=0.5&seed=2")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, noisefree_walk_0p5mps_seed2,
                  kNoiseFree + "&" + kPath + "&speed_mps=0.5&seed=2&gt=1")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, d435_walk_1p0mps_seed2, "synth:bin?" + kPath + "&speed_mps=1&seed=2")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TrackHandheld, noisefree_walk_1p0mps_seed2, kNoiseFree + "&" + kPath + "&speed_mps=1&seed=2&gt=1")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
