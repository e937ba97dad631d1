// The lib/stats kernels on every instruction set core/cpu_dispatch can pick: the force-closure
// sample count against a plain loop over the same draws, and whole Monte Carlo studies
// (float and double, with traces) byte for byte against the scalar path.
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/stats/fc_lut.hpp"
#include "probgrasp/stats/montecarlo.hpp"

using namespace probgrasp;
using namespace probgrasp::stats;

namespace {

/// The levels this CPU runs, scalar first (setSimdLevelCap cannot go above the CPU's).
std::vector<SimdLevel> levels() {
  std::vector<SimdLevel> l;
  for (SimdLevel s : {SimdLevel::Scalar, SimdLevel::Sse2, SimdLevel::Avx2}) {
    setSimdLevelCap(s);
    if (simdLevel() == s) l.push_back(s);
  }
  setSimdLevelCap(cpuSimdLevel());
  return l;
}

/// P(angle(r (sin a, 0, cos a) + n, z) <= theta_f), n ~ N(0, I) drawn as FcLut draws them
/// (stream 0 of the seed: x, y, z per trial), counted with std::atan2 in a plain loop.
double plainNodeProbability(double a, double r, double theta_f, std::uint64_t trials, std::uint64_t seed) {
  Rng rng = makeRng(seed, 0);
  std::uint64_t inside = 0;
  for (std::uint64_t i = 0; i < trials; ++i) {
    const double x = standardNormal(rng), y = standardNormal(rng), z = standardNormal(rng);
    const double gx = r * std::sin(a) + x, gz = r * std::cos(a) + z;
    inside += std::atan2(std::sqrt(gx * gx + y * y), gz) <= theta_f;
  }
  return static_cast<double>(inside) / static_cast<double>(trials);
}

TEST(StatsDispatch, ForceClosureCountIsThePlainLoopOnEveryLevel) {
  const double theta_f = 25.0 * 3.14159265358979323846 / 180.0;
  const std::uint64_t trials = 5003;  // not a multiple of any lane width: tails run too
  for (SimdLevel level : levels()) {
    setSimdLevelCap(level);
    for (auto [a, r] : {std::pair{0.0, 0.0}, std::pair{0.3, 1.5}, std::pair{1.1, 4.0}, std::pair{2.5, 0.7}}) {
      const double got = nodeProbabilityMonteCarlo(a, r, theta_f, trials, 7);
      // The plain loop's atan2 may round a sample on the cone's boundary the other way.
      EXPECT_NEAR(got, plainNodeProbability(a, r, theta_f, trials, 7), 1.5 / trials) << simdLevelName(level);
      EXPECT_GT(got, 0.0);
    }
  }
  setSimdLevelCap(cpuSimdLevel());
}

TEST(StatsDispatch, ForceClosureTableIsTheSameOnEveryLevel) {
  FcLutParams p;
  p.n_angle = 7;
  p.n_ratio = 9;
  p.trials = 3001;
  setSimdLevelCap(SimdLevel::Scalar);
  const std::vector<float> scalar = FcLut::build(p).values();
  for (SimdLevel level : levels()) {
    setSimdLevelCap(level);
    EXPECT_EQ(FcLut::build(p).values(), scalar) << simdLevelName(level);
  }
  setSimdLevelCap(cpuSimdLevel());
}

TEST(StatsDispatch, MonteCarloIsTheSameBytesOnEveryLevel) {
  const sensor::AhnD435Model d435;
  for (Precision precision : {Precision::Float, Precision::Double}) {
    MonteCarloParams p;
    p.trials = 300;
    p.n_tau0 = 5;  // 15 cells: lanes of 4 and 8 leave tails
    p.n_v0 = 3;
    p.precision = precision;
    p.trace_cells = {{1, 2}, {4, 0}};
    p.trace_trials = 200;
    setSimdLevelCap(SimdLevel::Scalar);
    const std::string scalar = toJson(runMonteCarlo(p, d435)).dump();
    for (SimdLevel level : levels()) {
      setSimdLevelCap(level);
      EXPECT_EQ(toJson(runMonteCarlo(p, d435)).dump(), scalar) << simdLevelName(level);
    }
  }
  setSimdLevelCap(cpuSimdLevel());
}

}  // namespace
