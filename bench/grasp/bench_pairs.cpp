// Contact pairing: brute force (lib/stats' pair probability over all n(n-1)/2 pairs) vs the
// accelerated search (grid, cone culling, single-side rejection, inline look-up) against
// the number of contacts on YCB-sized shapes; and extractContacts on an 80^3 (0.3 m)
// volume holding a fused-like cylinder on a table. One thread (the target is one
// core). The ratio is BM_PairsBruteForce / BM_PairsAccelerated at the same arguments.
#include <cmath>

#include <benchmark/benchmark.h>

#include "grasp_test_volumes.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/grasp/contacts.hpp"
#include "probgrasp/grasp/pairs.hpp"
#include "probgrasp/stats/fc_lut.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;

namespace {
constexpr double kPi = 3.14159265358979323846;

const stats::FcLut& table() {
  static const stats::FcLut lut = [] {
    stats::FcLutParams p;
    p.trials = 20000;  // the grid of the thesis; fewer trials only smooth less
    return stats::FcLut::build(p);
  }();
  return lut;
}

/// n contacts on a cylinder side (shape 0: radius 3.5 cm, 10 cm tall) or a sphere (shape 1:
/// radius 3.5 cm; a 5 cm radius would exceed the 8 cm opening and give no pair at all).
/// Gradients as the simulation volume gives them: ||mu_g|| = 2 vs / xi = 2/3 (3-voxel
/// truncation), 2 deg of direction noise, per-axis variance 2 / W with W in [40, 400]
/// (||mu_g|| / sigma_m from 3 to 9.4).
std::vector<Contact> shapeContacts(int shape, size_t n) {
  Rng rng = makeRng(2024, static_cast<std::uint64_t>(shape));
  std::vector<Contact> c(n);
  for (Contact& k : c) {
    Eigen::Vector3d u;
    if (shape == 0) {
      const double phi = uniform(rng, 0, 2 * kPi);
      u = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0);
      k.position = 0.035 * u + Eigen::Vector3d(0, 0, uniform(rng, -0.05, 0.05));
    } else {
      u = Eigen::Vector3d(standardNormal(rng), standardNormal(rng), standardNormal(rng)).normalized();
      k.position = 0.035 * u;
    }
    const Eigen::Vector3d noise(standardNormal(rng), standardNormal(rng), standardNormal(rng));
    k.normal = (u + (2 * kPi / 180) * noise).normalized();
    k.gradient = (2.0 / 3.0) * k.normal;
    for (int a = 0; a < 3; ++a) k.gradient_var[a] = 2.0 / uniform(rng, 40, 400);
  }
  return c;
}

void pairsBench(benchmark::State& state, bool accelerated) {
  setThreadCount(1);
  const std::vector<Contact> c = shapeContacts(static_cast<int>(state.range(0)), static_cast<size_t>(state.range(1)));
  const stats::FcLut& lut = table();
  const PairParams p;
  PairStats st;
  for (auto _ : state) {
    auto pairs = accelerated ? findPairs(c, lut, p, &st) : findPairsBruteForce(c, lut, p, &st);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["contacts"] = double(c.size());
  state.counters["pairs"] = double(st.kept);
  state.counters["evaluated"] = double(st.candidates_visited);
}

void BM_PairsBruteForce(benchmark::State& state) { pairsBench(state, false); }
void BM_PairsAccelerated(benchmark::State& state) { pairsBench(state, true); }

void BM_AntipodalPairs(benchmark::State& state) {
  setThreadCount(1);
  const std::vector<Contact> c = shapeContacts(static_cast<int>(state.range(0)), static_cast<size_t>(state.range(1)));
  PairStats st;
  for (auto _ : state) {
    auto pairs = findAntipodalPairs(c, PairParams{}, &st);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs"] = double(st.kept);
}

void shapeArgs(benchmark::internal::Benchmark* b) {
  for (int shape : {0, 1})
    for (int n : {250, 500, 1000, 2000, 4000}) b->Args({shape, n});
  b->ArgNames({"shape", "contacts"})->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_PairsBruteForce)->Apply(shapeArgs);
BENCHMARK(BM_PairsAccelerated)->Apply(shapeArgs);
BENCHMARK(BM_AntipodalPairs)->Apply(shapeArgs);

/// The simulation volume (Table 9: 0.3 m, 80^3, xi = 3 voxels) with a 3.5 cm x 12 cm
/// cylinder standing on a table, filled like a fused volume: every block allocated,
/// mu = d / xi + N(0, 0.03^2) in the band, W from 20 (far side) to 200 (seen side), free
/// space NaN in front of the band, unknown behind it.
const fusion::TsdfVolume& fusedCylinder() {
  static const fusion::TsdfVolume vol = [] {
    fusion::TsdfVolume v = testvol::makeVolume(
        Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.3)), 0.3 / 80, 3 * 0.3 / 80);
    const Eigen::Vector3d c(0.151, 0.149, 0.1 + 0.06);
    const auto cyl = testvol::cylinderSdf(c, 0.035, 0.06);
    const auto sdf = [&](const Eigen::Vector3d& p) { return std::min(cyl(p), p.z() - 0.1); };
    Rng rng = makeRng(5);
    testvol::fill(v, sdf, [&](const Eigen::Vector3i&, const Eigen::Vector3d& p) {
      const double seen = 0.5 * (1 + std::cos(std::atan2(p.y() - c.y(), p.x() - c.x())));
      return float(20 + 180 * seen);
    });
    const Eigen::Vector3i dims = v.voxelDims();
    for (int z = 0; z < dims.z(); ++z)
      for (int y = 0; y < dims.y(); ++y)
        for (int x = 0; x < dims.x(); ++x) {
          auto val = v.voxel({x, y, z});
          if (!val || !(val->W > 0) || !std::isfinite(val->mu)) continue;
          val->mu = std::clamp(float(val->mu + 0.03 * standardNormal(rng)), -1.f, 1.f);
          v.setVoxel({x, y, z}, *val);
        }
    return v;
  }();
  return vol;
}

void BM_ExtractContacts80(benchmark::State& state) {
  setThreadCount(1);
  const fusion::TsdfVolume& vol = fusedCylinder();
  const fusion::FusionParams fp = testvol::handParams(vol, 0.5);
  // The target's box: the cylinder plus 1 cm, down into the table.
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0.151 - 0.045, 0.149 - 0.045, 0.09),
                                Eigen::Vector3d(0.151 + 0.045, 0.149 + 0.045, 0.23));
  ContactParams p;
  p.neighbour_consistency = state.range(0) != 0;
  ContactStats st;
  for (auto _ : state) {
    ContactSet s = extractContacts(vol, fp, box, p);
    st = s.stats;
    benchmark::DoNotOptimize(s.contacts.data());
  }
  state.counters["crossings"] = double(st.crossings);
  state.counters["kept"] = double(st.kept);
  state.counters["rejected_up"] = double(st.rejected_up);
  state.counters["rejected_neighbours"] = double(st.rejected_neighbours);
}
BENCHMARK(BM_ExtractContacts80)->Arg(0)->Arg(1)->ArgName("eq96")->Unit(benchmark::kMillisecond);

/// Contacts of that volume then pairs: the probabilistic evaluator's first two stages.
void BM_ContactsAndPairs80(benchmark::State& state) {
  setThreadCount(1);
  const fusion::TsdfVolume& vol = fusedCylinder();
  const fusion::FusionParams fp = testvol::handParams(vol, 0.5);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0.151 - 0.045, 0.149 - 0.045, 0.09),
                                Eigen::Vector3d(0.151 + 0.045, 0.149 + 0.045, 0.23));
  const stats::FcLut& lut = table();
  size_t contacts = 0, pairs = 0;
  for (auto _ : state) {
    const ContactSet s = extractContacts(vol, fp, box, ContactParams{});
    const auto q = findPairs(s.contacts, lut, PairParams{});
    contacts = s.contacts.size();
    pairs = q.size();
    benchmark::DoNotOptimize(q.data());
  }
  state.counters["contacts"] = double(contacts);
  state.counters["pairs"] = double(pairs);
}
BENCHMARK(BM_ContactsAndPairs80)->Unit(benchmark::kMillisecond);

}  // namespace

// bench_grasp is one binary for all of bench/grasp/bench_*.cpp; bench_planner.cpp has its
// own main (one TBB thread, scene registration). This weak default lets bench_pairs.cpp
// link on its own and gives way to that one when both are built.
__attribute__((weak)) int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
