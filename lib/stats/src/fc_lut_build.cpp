// Builds the force-closure probability table by seeded sampling: eq 102-106, note 16.
#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/stats/fc_lut.hpp"
#include "stats_kernels.hpp"

namespace probgrasp::stats {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr size_t kBlock = 1024;  // samples per cache block

// The shared samples n_s ~ N(0, I) of stream 0 (structure of arrays; ny is stored squared).
struct Samples {
  std::vector<double> x, y2, z;
};

Samples drawSamples(std::uint64_t trials, std::uint64_t seed) {
  Samples s;
  s.x.resize(trials);
  s.y2.resize(trials);
  s.z.resize(trials);
  Rng rng = makeRng(seed, 0);
  for (std::uint64_t i = 0; i < trials; ++i) {
    s.x[i] = standardNormal(rng);
    const double y = standardNormal(rng);
    s.y2[i] = y * y;
    s.z[i] = standardNormal(rng);
  }
  return s;
}

std::vector<double> rowCounts(const Samples& s, double angle, const std::vector<double>& ratios, double tan_sq) {
  std::vector<double> counts(ratios.size(), 0.0);
  const size_t n = s.x.size();
  const detail::CountKernel countInside = detail::kernelsFor(simdLevel()).count_inside;
  for (size_t b = 0; b < n; b += kBlock) {
    const size_t len = std::min(kBlock, n - b);
    countInside(s.x.data() + b, s.y2.data() + b, s.z.data() + b, len, std::sin(angle), std::cos(angle), ratios.data(),
                static_cast<int>(ratios.size()), tan_sq, counts.data());
  }
  return counts;
}
}  // namespace

void FcLutParams::validate() const {
  auto need = [](bool ok, const char* field, const std::string& what) {
    if (!ok) throwUsageError(field, what);
  };
  need(n_angle >= 2 && n_angle <= 100000, "n_angle", "must be in [2, 100000]");
  need(n_ratio >= 2 && n_ratio <= 100000, "n_ratio", "must be in [2, 100000]");
  need(std::isfinite(angle_max_rad) && angle_max_rad > 0 && angle_max_rad <= 3.14159265358979323846, "angle_max_rad",
       "must be in (0, pi]");
  need(std::isfinite(ratio_max) && ratio_max > 0, "ratio_max", "must be > 0");
  need(trials >= 1 && trials <= 100000000ULL, "trials", "must be in [1, 1e8]");
  need(std::isfinite(friction_angle_deg) && friction_angle_deg > 0 && friction_angle_deg < 90, "friction_angle_deg",
       "must be in (0, 90) degrees");
}

double nodeProbabilityMonteCarlo(double angle_rad, double ratio, double friction_angle_rad, std::uint64_t trials,
                                 std::uint64_t seed) {
  const Samples s = drawSamples(trials, seed);
  const double t = std::tan(friction_angle_rad);
  return rowCounts(s, angle_rad, {ratio}, t * t)[0] / static_cast<double>(trials);
}

FcLut FcLut::build(const FcLutParams& p) {
  p.validate();
  const Samples s = drawSamples(p.trials, p.seed);
  const double t = std::tan(p.friction_angle_deg * kDegToRad);
  std::vector<double> ratios(p.n_ratio);
  for (int j = 0; j < p.n_ratio; ++j) ratios[j] = (j + 1) * p.ratio_max / p.n_ratio;
  std::vector<float> values(static_cast<size_t>(p.n_angle) * p.n_ratio);
  parallelForChunks(static_cast<size_t>(p.n_angle), 1, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const double angle = static_cast<double>(i) * p.angle_max_rad / (p.n_angle - 1);
      const auto counts = rowCounts(s, angle, ratios, t * t);
      for (int j = 0; j < p.n_ratio; ++j)
        values[i * p.n_ratio + j] = static_cast<float>(counts[j] / static_cast<double>(p.trials));
    }
  });
  return FcLut(p, std::move(values));
}

FcLut::FcLut(const FcLutParams& params, std::vector<float> values) : params_(params), values_(std::move(values)) {
  params_.validate();
  if (values_.size() != static_cast<size_t>(params_.n_angle) * params_.n_ratio)
    throwUsageError("values", "expected n_angle x n_ratio values");
  prepare();
}

void FcLut::prepare() {
  zero_limit_ = static_cast<float>((1.0 - std::cos(params_.friction_angle_deg * kDegToRad)) / 2.0);
  inv_da_ = (params_.n_angle - 1) / params_.angle_max_rad;
  inv_dr_ = params_.n_ratio / params_.ratio_max;
}

}  // namespace probgrasp::stats
