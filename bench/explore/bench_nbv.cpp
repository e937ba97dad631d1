// Table 7 analogue (thesis 4.3.2): the information-gain evaluation of all 16 view candidates
// on 80^3 Table 9 volumes of fused tabletop scenes (YCB objects from datasets/ycb,
// procedural ones otherwise), ~2000 evaluations over randomised scenes and camera poses,
// every gain timed in the same run on the same (scene, pose) draws; mean +- std after the
// eq 72 outlier rule (|m - quartiles| > 1.5 IQR). Plain main (not Google Benchmark's loop):
// the protocol is the thesis's, not a repetition count.
//
//   bench_explore [--evaluations N] [--threads T] [--seed S] [--views-max K]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/explore/next_best_view.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/synth/synth.hpp"
#include "simulation_fusion.hpp"

using namespace probgrasp;

namespace {

struct Target {
  std::string name;
  std::unique_ptr<fusion::Integrator> fused;
  fusion::FusionParams fp;
  Eigen::AlignedBox3d bbox;
  std::unique_ptr<explore::ViewPlanner> planner;
  double prepare_ms = 0;
};

// Table 9 fusion settings (configs/fusion/simulation.yaml): 0.3 m cube, 80^3 voxels.
fusion::FusionParams table9(const Eigen::Vector3d& target) {
  fusion::FusionParams p = test_support::simulationFusionParams();
  p.variant = fusion::Variant::Proposed;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(target.x() - 0.15, target.y() - 0.15, -0.03),
                                 Eigen::Vector3d(target.x() + 0.15, target.y() + 0.15, 0.27));
  return p;
}

// Fuses the first `frames` views of a 16-view tabletop scene.
Target fuseScene(const std::string& object, std::uint64_t seed, size_t frames) {
  const std::string spec = "synth:tabletop?object=" + object + "&views=16&seed=" + std::to_string(seed);
  auto seq = io::openDataset(spec);
  Target t;
  t.name = object + " seed " + std::to_string(seed) + " views " + std::to_string(frames);
  t.bbox = seq->scene().objects.at(0).worldBounds().value();
  t.fp = table9(t.bbox.center());
  const auto noise = sensor::makeNoiseModel(t.fp.sensor);
  t.fused = fusion::fuseSequence(*seq, t.fp, *noise, nullptr, 0, frames).integrator;
  t.fp = t.fused->params();
  const auto t0 = std::chrono::steady_clock::now();
  t.planner = std::make_unique<explore::ViewPlanner>(explore::GridGeometry::of(t.fused->volume()), t.bbox,
                                                     explore::defaultSensorIntrinsics());
  t.prepare_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

// CPU time of the whole process [ms] (all threads): what a loaded machine's preemption does
// not inflate.
double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

double quantile(std::vector<double> v, double q) {  // linear interpolation (numpy's default)
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

struct Summary {
  double mean = 0, std = 0, median = 0;
  size_t kept = 0, outliers = 0;
};

// Eq 72: drop m < Q25 - 1.5 IQR or m > Q75 + 1.5 IQR, then mean and (population) std.
Summary summarise(const std::vector<double>& ms) {
  const double q25 = quantile(ms, 0.25), q75 = quantile(ms, 0.75), iqr = q75 - q25;
  std::vector<double> kept;
  for (double m : ms)
    if (!(m < q25 - 1.5 * iqr || m > q75 + 1.5 * iqr)) kept.push_back(m);
  Summary s;
  s.kept = kept.size();
  s.outliers = ms.size() - kept.size();
  for (double m : kept) s.mean += m;
  s.mean /= double(kept.size());
  for (double m : kept) s.std += (m - s.mean) * (m - s.mean);
  s.std = std::sqrt(s.std / double(kept.size()));
  s.median = quantile(ms, 0.5);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int evaluations = 2000, threads = 2, views_max = 4;
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--evaluations")
      evaluations = std::atoi(argv[i + 1]);
    else if (a == "--threads")
      threads = std::atoi(argv[i + 1]);
    else if (a == "--seed")
      seed = std::strtoull(argv[i + 1], nullptr, 10);
    else if (a == "--views-max")
      views_max = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_explore [--evaluations N] [--threads T] [--seed S] [--views-max K]\n");
      return 2;
    }
  }
  setThreadCount(threads);
  synth::registerDatasetKind();
  const bool ycb =
      std::filesystem::exists(std::filesystem::path(PROBGRASP_SOURCE_DIR) / "datasets" / "ycb" / "YcbMustardBottle");
  const std::vector<std::string> objects =
      ycb ? std::vector<std::string>{"YcbMustardBottle", "YcbTomatoSoupCan", "YcbPowerDrill", "cylinder"}
          : std::vector<std::string>{"cylinder", "box", "superquadric", "sphere"};
  // The scenes, generated once: each object with 1, 2 and views_max fused views.
  std::vector<Target> targets;
  for (size_t o = 0; o < objects.size(); ++o)
    for (int k : {1, 2, views_max}) targets.push_back(fuseScene(objects[o], seed + o, static_cast<size_t>(k)));
  std::fprintf(stderr, "%zu fused scenes\n", targets.size());

  const explore::GainKind gains[] = {explore::GainKind::AverageEntropy, explore::GainKind::SummedEntropy,
                                     explore::GainKind::RearSide, explore::GainKind::UnknownCount};
  std::vector<std::vector<double>> ms(4), cpu(4);
  std::vector<double> visible;
  Rng rng = makeRng(seed, 72);
  for (int e = 0; e < evaluations; ++e) {
    const Target& t = targets[static_cast<size_t>(e) % targets.size()];
    // A random current camera on the hemisphere over the target, looking at it.
    const double theta = uniform(rng, 15, 60) * M_PI / 180, phi = uniform(rng, 0, 2 * M_PI), r = uniform(rng, 0.4, 0.6);
    const Transform T_W_C = explore::candidatePose(t.bbox.center(), theta, phi, r);
    // Rotate which gain goes first so cache warm-up favours none.
    for (int g = 0; g < 4; ++g) {
      const int gi = (g + e) % 4;
      const double c0 = processCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      const explore::NbvResult res = t.planner->plan(t.fused->volume(), t.fp, T_W_C, gains[gi]);
      ms[static_cast<size_t>(gi)].push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpu[static_cast<size_t>(gi)].push_back(processCpuMs() - c0);
      if (gi == 0) {
        double v = 0;
        for (const auto& c : res.candidates) v += double(c.visible_voxels);
        visible.push_back(v / double(res.candidates.size()));
      }
    }
  }
  double prepare = 0;
  for (const Target& t : targets) prepare += t.prepare_ms;
  std::printf("Table 7 analogue: %d evaluations x 16 candidates, %zu scenes (%s), %d threads, seed %llu\n", evaluations,
              targets.size(), ycb ? "YCB + cylinder" : "procedural", threads, static_cast<unsigned long long>(seed));
  std::printf("mean visible voxels per candidate: %.0f; planner construction (rays, Alg 3): %.1f ms mean\n",
              std::accumulate(visible.begin(), visible.end(), 0.0) / double(visible.size()),
              prepare / double(targets.size()));
  std::printf(
      "| gain | wall mean +- std [ms] (eq 72) | wall median [ms] | outliers | CPU (all threads) mean +- std [ms] | CPU "
      "median [ms] |\n"
      "|---|---|---|---|---|---|\n");
  Summary s[4], c[4];
  for (int g = 0; g < 4; ++g) {
    s[g] = summarise(ms[static_cast<size_t>(g)]);
    c[g] = summarise(cpu[static_cast<size_t>(g)]);
    std::printf("| %s | %.2f +- %.2f | %.2f | %zu | %.2f +- %.2f | %.2f |\n", explore::gainName(gains[g]).c_str(),
                s[g].mean, s[g].std, s[g].median, s[g].outliers, c[g].mean, c[g].std, c[g].median);
  }
  std::printf("average-entropy / rear-side (means): wall %.2f, CPU %.2f\n", s[0].mean / s[2].mean,
              c[0].mean / c[2].mean);
  std::printf("anchors (thesis Table 7): proposed 24 +- 19 ms on 8 cores, Breyer et al. 2022 95 +- 48 ms\n");
  return 0;
}
