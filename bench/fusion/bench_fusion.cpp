// Per-frame integration time of every fusion variant and both Open3D volumes on the same
// frames, one process (issue 3): 640x480 and 1280x1024 at 0.5 mm / 1.5 mm voxels over a
// 0.15 m cube (ROBI scale) and 3.75 mm voxels in a 0.3 m cube (simulation scale), one
// thread and all threads; memory per volume; extraction time; then a ratio table against
// Open3D's VoxelBlockGrid. Frames are analytic (a bin floor with spheres), 8 views.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include <benchmark/benchmark.h>

#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

struct Scale {
  const char* name;
  int width, height;
  double voxel, trunc, cube, depth;
};

const Scale kScales[] = {
    {"robi-640x480-0.5mm", 640, 480, 0.0005, 0.0015, 0.15, 0.5},
    {"robi-640x480-1.5mm", 640, 480, 0.0015, 0.0045, 0.15, 0.5},
    {"robi-1280x1024-0.5mm", 1280, 1024, 0.0005, 0.0015, 0.15, 0.5},
    {"robi-1280x1024-1.5mm", 1280, 1024, 0.0015, 0.0045, 0.15, 0.5},
    {"sim-640x480-3.75mm", 640, 480, 0.00375, 0.01125, 0.3, 0.5},
    {"sim-1280x1024-3.75mm", 1280, 1024, 0.00375, 0.01125, 0.3, 0.5},
};
constexpr int kFrames = 8;

Transform lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  Transform T = Transform::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

struct Data {
  Intrinsics k;
  std::vector<DepthFrame> frames;
  Eigen::AlignedBox3d box;
};

/// A bin floor at the bottom of the cube with spheres on it, seen from 8 poses on a cap.
const Data& data(int s) {
  static std::map<int, Data> cache;
  auto it = cache.find(s);
  if (it != cache.end()) return it->second;
  const Scale& sc = kScales[s];
  Data d;
  d.k.width = sc.width;
  d.k.height = sc.height;
  d.k.fx = d.k.fy = sc.width / 2.0 / (0.65 * sc.cube / sc.depth);  // image spans ~1.3 cube widths
  d.k.cx = (sc.width - 1) / 2.0;
  d.k.cy = (sc.height - 1) / 2.0;
  const Eigen::Vector3d centre(0, 0, 0);
  const double h = sc.cube / 2;
  d.box = Eigen::AlignedBox3d(centre - Eigen::Vector3d::Constant(h), centre + Eigen::Vector3d::Constant(h));
  struct Sphere {
    Eigen::Vector3d c;
    double r;
  };
  std::vector<Sphere> spheres;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.4 * i, rr = (0.15 + 0.06 * (i % 4)) * sc.cube;
    const double r = sc.cube * (0.06 + 0.02 * (i % 3));
    spheres.push_back({Eigen::Vector3d(rr * std::cos(a) * 0.8, rr * std::sin(a) * 0.8, -h + r * 0.7), r});
  }
  const double floor_z = -h + 0.01 * sc.cube;
  for (int f = 0; f < kFrames; ++f) {
    const double phi = 2 * M_PI * f / kFrames, elev = 1.2;
    const Eigen::Vector3d eye = centre + sc.depth * Eigen::Vector3d(std::cos(phi) * std::cos(elev),
                                                                    std::sin(phi) * std::cos(elev), std::sin(elev));
    DepthFrame fr;
    fr.index = f;
    fr.T_W_C = lookAt(eye, centre);
    fr.depth = DepthImage(sc.width, sc.height, 0.f);
    const Eigen::Matrix3d R = fr.T_W_C.linear();
    for (int v = 0; v < sc.height; ++v)
      for (int u = 0; u < sc.width; ++u) {
        const Eigen::Vector3d dir = R * Eigen::Vector3d((u - d.k.cx) / d.k.fx, (v - d.k.cy) / d.k.fy, 1.0);
        double best = dir.z() < 0 ? (floor_z - eye.z()) / dir.z() : 1e9;
        for (const Sphere& sp : spheres) {
          const Eigen::Vector3d oc = eye - sp.c;
          const double a = dir.squaredNorm(), b = 2 * oc.dot(dir), c = oc.squaredNorm() - sp.r * sp.r;
          const double disc = b * b - 4 * a * c;
          if (disc < 0) continue;
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          if (t > 0 && t < best) best = t;
        }
        if (best < 5) fr.depth(u, v) = static_cast<float>(best);
      }
    d.frames.push_back(std::move(fr));
  }
  return cache.emplace(s, std::move(d)).first->second;
}

FusionParams paramsFor(int s, Variant v) {
  const Scale& sc = kScales[s];
  FusionParams p;
  p.variant = v;
  p.voxel_size_m = sc.voxel;
  p.truncation_m = sc.trunc;
  p.bounds = data(s).box;
  p.allocation = "sparse";
  p.sensor = "ensenso";
  p.open3d_block_count = 40000;
  return p;
}

const sensor::NoiseModel& noise() {
  static const auto n = sensor::makeNoiseModel("ensenso");
  return *n;
}

void BM_Integrate(benchmark::State& state, int s, Variant v, int threads) {
  setThreadCount(threads);
  const Data& d = data(s);
  size_t mem = 0, vox = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto integ = makeIntegrator(paramsFor(s, v), noise());
    state.ResumeTiming();
    for (const auto& f : d.frames) integ->integrate(f, d.k);
    state.PauseTiming();
    mem = integ->memoryBytes();
    vox = integ->allocatedVoxels();
    integ.reset();
    state.ResumeTiming();
  }
  state.counters["memory_MB"] = mem / 1e6;
  state.counters["bytes_per_voxel"] = vox ? double(mem) / vox : 0;
  state.counters["allocated_Mvoxels"] = vox / 1e6;
}

void BM_Extract(benchmark::State& state, int s, Variant v) {
  setThreadCount(1);
  const Data& d = data(s);
  auto integ = makeIntegrator(paramsFor(s, v), noise());
  for (const auto& f : d.frames) integ->integrate(f, d.k);
  size_t n = 0;
  for (auto _ : state) {
    const auto pts = integ->extractSurface({});
    n = pts.size();
    benchmark::DoNotOptimize(pts.data());
  }
  state.counters["points"] = n;
}

/// Ray cast of a 4-frame volume from the second fused pose: time, and the share of the
/// pixels whose input depth lies in measured voxels that the ray cast hits (coverage).
void BM_Raycast(benchmark::State& state, int s, Variant v) {
  setThreadCount(1);
  const Data& d = data(s);
  auto integ = makeIntegrator(paramsFor(s, v), noise());
  for (int i = 0; i < 4; ++i) integ->integrate(d.frames[static_cast<size_t>(i)], d.k);
  const DepthFrame& f = d.frames[1];
  RaycastResult r;
  for (auto _ : state) {
    r = raycast(integ->volume(), d.k, f.T_W_C);
    benchmark::DoNotOptimize(r.depth.data());
  }
  size_t eligible = 0, hit = 0, valid = 0;
  double err = 0;
  for (int y = 0; y < d.k.height; ++y)
    for (int x = 0; x < d.k.width; ++x) {
      const double z = f.depth(x, y);
      if (!(z > 0)) continue;
      ++valid;
      const Eigen::Vector3d P = f.T_W_C * Eigen::Vector3d((x - d.k.cx) / d.k.fx * z, (y - d.k.cy) / d.k.fy * z, z);
      if (!integ->volume().distance(P)) continue;
      ++eligible;
      if (r.depth(x, y) > 0) {
        ++hit;
        err += std::abs(r.depth(x, y) - z);
      }
    }
  state.counters["valid_px"] = double(valid);
  state.counters["measured_px"] = double(eligible);
  state.counters["hit_share"] = eligible ? double(hit) / double(eligible) : 0.0;
  state.counters["mean_err_voxels"] = hit ? err / double(hit) / kScales[s].voxel : 0.0;
}

struct Row {
  double ms_per_frame;
  double cpu_ms_per_frame;
  double bytes_per_voxel;
  double memory_mb;
};
std::map<std::string, Row> g_rows;

class TableReporter : public benchmark::ConsoleReporter {
 public:
  // With --benchmark_repetitions=N the table takes each benchmark's median (a single run on
  // the shared 2-core machine moves by +-20 %); otherwise its one run.
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string& key = r.run_name.function_name;
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name != "median") continue;
        medians_.insert(key);
      } else if (medians_.count(key)) {
        continue;
      }
      const double ms = r.GetAdjustedRealTime();  // unit set to ms below
      auto get = [&](const char* c) { return r.counters.count(c) ? double(r.counters.at(c)) : 0.0; };
      g_rows[key] = {ms / kFrames, r.GetAdjustedCPUTime() / kFrames, get("bytes_per_voxel"), get("memory_MB")};
    }
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  std::set<std::string> medians_;
};

std::vector<Variant> benchVariants() {
  std::vector<Variant> v = {Variant::Proposed, Variant::SensorModel, Variant::BylowExp,
                            Variant::BylowLin, Variant::BylowConst,  Variant::Traditional};
  if (variantAvailable(Variant::Open3D)) {
    v.push_back(Variant::Open3D);
    v.push_back(Variant::Open3DScalable);
  }
  return v;
}

std::string name(int s, Variant v, int threads) {
  return std::string("integrate/") + kScales[s].name + "/" + variantName(v) + "/threads:" + std::to_string(threads);
}

}  // namespace

int main(int argc, char** argv) {
  const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int s = 0; s < static_cast<int>(std::size(kScales)); ++s)
    for (int threads : {1, all})
      for (Variant v : benchVariants()) {
        // The legacy volume is ~50x slower than the rest here: one thread only, to keep
        // the run within minutes on a shared machine.
        // At 0.5 mm it allocates ~8x the voxels of the others and took ~0.85 s per frame
        // (640x480, one thread): run it only at the coarser scales unless asked for.
        if (v == Variant::Open3DScalable &&
            (threads != 1 || (kScales[s].voxel < 0.001 && !std::getenv("PROBGRASP_BENCH_SCALABLE_ALL"))))
          continue;
        benchmark::RegisterBenchmark(name(s, v, threads).c_str(), BM_Integrate, s, v, threads)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1)
            ->UseRealTime();
      }
  for (Variant v : benchVariants())
    benchmark::RegisterBenchmark((std::string("extract/") + kScales[0].name + "/" + variantName(v)).c_str(), BM_Extract,
                                 0, v)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3)
        ->UseRealTime();
  for (Variant v : {Variant::Proposed, Variant::Traditional})
    benchmark::RegisterBenchmark((std::string("raycast/") + kScales[0].name + "/" + variantName(v)).c_str(), BM_Raycast,
                                 0, v)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3)
        ->UseRealTime();
  benchmark::Initialize(&argc, argv);
  TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\nPer-frame integration [ms] (%d frames, same input), ratio to open3d VoxelBlockGrid, memory\n",
              kFrames);
  std::printf("(kernels: %s; PROBGRASP_SIMD=scalar|sse2|avx2 caps them)\n", simdLevelName(simdLevel()).c_str());
  std::printf(
      "(wall = real time; cpu = main-thread CPU time, the fairer number on a shared machine for 1 thread;\n"
      " medians when run with --benchmark_repetitions=N)\n");
  std::printf("%-24s %-8s %-16s %10s %8s %10s %8s %12s %10s\n", "scale", "threads", "variant", "wall_ms", "ratio",
              "cpu_ms", "ratio", "bytes/voxel", "MB");
  for (int s = 0; s < static_cast<int>(std::size(kScales)); ++s)
    for (int threads : {1, all}) {
      const auto ref = g_rows.find(name(s, Variant::Open3D, threads));
      for (Variant v : benchVariants()) {
        const auto it = g_rows.find(name(s, v, threads));
        if (it == g_rows.end()) continue;
        const bool have = ref != g_rows.end();
        const double ratio = have ? it->second.ms_per_frame / ref->second.ms_per_frame : NAN;
        const double cratio = have ? it->second.cpu_ms_per_frame / ref->second.cpu_ms_per_frame : NAN;
        std::printf("%-24s %-8d %-16s %10.2f %8.2f %10.2f %8.2f %12.1f %10.1f\n", kScales[s].name, threads,
                    variantName(v).c_str(), it->second.ms_per_frame, ratio, it->second.cpu_ms_per_frame, cratio,
                    it->second.bytes_per_voxel, it->second.memory_mb);
      }
    }
  benchmark::Shutdown();
  return 0;
}
