#pragma once
// Monte Carlo grid search for the priors (tau0^2, v0) of the proposed voxel update:
// thesis 3.3.2, eq 57-60, Table 6, Fig 29-31, THESIS-NOTES notes 2 and 8. Runs in metres.
//
// One trial: a depth z ~ U(z_min, z_max) and an incidence angle theta ~ U(0, theta_max)
// (once per trial, or once per measurement), the sensor's sigma_z(z, theta), and M
// measurements t_i = n_i * sqrt(sigma_i^2 + tau_k^2) with n_i ~ N(0, 1). Each trial's
// draws depend only on (seed, trial index) and are shared by every (tau0^2, v0) cell and
// every tau_k scenario (common random numbers: the same noisy sequence is fused by all
// cells, so cell differences are not buried in between-cell sampling noise, and the
// random numbers are drawn once instead of 405 times). Each cell fuses the sequence with
// fusion::probabilisticUpdate (Alg 2), the very function the TSDF volume runs; the
// reference "optimal estimator" fuses it with fusion::inverseVarianceUpdate using the
// true variance sigma_i^2 + tau_k^2.
//
// Metrics after M measurements, per cell and scenario k (eq 59-60, note 8):
//   ME_k = mean_n |mu_hat|,   WE_k = sum_n |mu_hat| R^0.5 / sum_n R^0.5,
// where R = sum_i 1/(sigma_i^2 + max(tau_hat_{i-1}^2, 0)) is exactly the accumulated
// weight W of Alg 2 (tau_hat_{i-1}^2 is the running estimate in effect when measurement
// i is fused, clipped where it enters the weight as in Alg 2). ME and WE of a cell are
// the means over the |K| scenarios (eq 59 divides by N |K|; for WE the numerator and
// denominator sums run over k and n as printed in eq 60).
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace YAML {
class Node;
}

namespace probgrasp {
class StageTimer;
}
namespace probgrasp::sensor {
class NoiseModel;
}

namespace probgrasp::stats {

enum class DrawMode { PerTrial, PerMeasurement };
enum class Precision { Float, Double };

struct MonteCarloParams {
  double z_min_m = 0.2;          ///< eq 57
  double z_max_m = 1.2;          ///< eq 57
  double theta_max_deg = 85.0;   ///< eq 58 (theta ~ U(0, theta_max))
  int measurements = 60;         ///< t_max of Table 6
  double tau_max_m = 0.015;      ///< Table 6: tau_k^2 = k/(n_tau-1) tau_max^2
  int n_tau = 5;                 ///< |K|
  double tau0_sq_max_m2 = 3e-4;  ///< Table 6: 3 cm^2; tau0_l^2 = l/(n_tau0-1) tau0_sq_max
  int n_tau0 = 9;
  double v0_max_m4 = 5e-8;  ///< Table 6 (note 8); v0_m = m/(n_v0-1) v0_max
  int n_v0 = 9;
  std::uint64_t trials = 100000;  ///< N per cell (note 8: text 100000, Table 6 10000)
  DrawMode draw = DrawMode::PerTrial;
  Precision precision = Precision::Float;                ///< arithmetic of the cell updates
  std::vector<std::pair<int, int>> trace_cells{{3, 3}};  ///< (l, m) cells for Fig 31
  std::uint64_t trace_trials = 20000;                    ///< trials (the first ones) kept for the Fig 31 quantiles
  std::uint64_t seed = 1;
  std::string sensor = "d435";  ///< noise model name or YAML path (resolved by the caller)

  /// Throws UsageError naming the field for impossible values.
  void validate() const;
  double tauSq(int k) const;
  double tau0Sq(int l) const;
  double v0(int m) const;
};

/// Overlays the keys present in a `montecarlo:` YAML section (units in the key names,
/// see configs/montecarlo.yaml). Throws DataError naming `source` and the key.
void applyMonteCarloConfig(const YAML::Node& section, const std::string& source, MonteCarloParams& p);
nlohmann::json toJson(const MonteCarloParams& p);
DrawMode parseDrawMode(const std::string& text, const std::string& field);
Precision parsePrecision(const std::string& text, const std::string& field);

struct MonteCarloCell {
  int l = 0, m = 0;
  double tau0_sq = 0, v0 = 0;
  double me = 0, we = 0;        ///< means over the scenarios k (eq 59, 60) [m]
  double me_se = 0, we_se = 0;  ///< their standard errors over the N trials [m]
  /// Standard errors of me - me(argmin ME cell) and we - we(argmin WE cell): paired over
  /// the common random numbers, so much smaller than the level errors [m].
  double me_diff_se = 0, we_diff_se = 0;
  std::vector<double> me_k, we_k;  ///< per scenario k [m]
};

/// Per-step quantiles over the traced trials (Fig 31), indexed [k][step].
struct QuantileTrace {
  std::vector<std::vector<std::array<double, 3>>> mu;      ///< q25, median, q75 of mu_hat [m]
  std::vector<std::vector<std::array<double, 3>>> tau_sq;  ///< q25, median, q75 of tau_hat^2 [m^2]
};

struct MonteCarloResult {
  MonteCarloParams params;
  std::string sensor;
  std::vector<MonteCarloCell> cells;    ///< l-major: index l * n_v0 + m
  MonteCarloCell optimal;               ///< inverse-variance weighting with the true variances (l = m = -1)
  size_t argmin_me = 0, argmin_we = 0;  ///< indices into cells
  std::vector<std::pair<std::pair<int, int>, QuantileTrace>> traces;
  QuantileTrace optimal_trace;  ///< mu only (tau_sq empty)
  std::uint64_t traced_trials = 0;
  double updates = 0;  ///< voxel updates performed by Alg 2
  double wall_s = 0;   ///< wall time of the simulation

  const MonteCarloCell& cell(int l, int m) const { return cells[static_cast<size_t>(l * params.n_v0 + m)]; }
};

/// The draws of one trial (shared by every cell and scenario): sigma_i^2 [m^2] and the
/// standard normals n_i. Depends only on (params.seed, trial).
struct TrialDraws {
  std::vector<double> sigma_sq, normal;
};
TrialDraws drawTrial(const MonteCarloParams& p, const sensor::NoiseModel& model, std::uint64_t trial);
/// t_i of scenario k: n_i sqrt(sigma_i^2 + tau_k^2).
std::vector<double> measurements(const TrialDraws& d, double tau_sq);

/// Runs the grid. Parallel over fixed chunks of trials: identical results for any
/// thread count. `timer` (optional) receives the stages "montecarlo.simulate" and
/// "montecarlo.quantiles".
MonteCarloResult runMonteCarlo(const MonteCarloParams& p, const sensor::NoiseModel& model, StageTimer* timer = nullptr);

nlohmann::json toJson(const MonteCarloResult& r);
/// Reads the "parameters" object of a result or shard file; throws DataError naming
/// `source` and the key.
MonteCarloParams monteCarloParamsFromJson(const nlohmann::json& j, const std::string& source);

/// Trials are simulated in fixed chunks of 1000 (the unit of sharding); how many a run has.
size_t monteCarloChunks(const MonteCarloParams& p);

/// Shard i of n of a run, for sweeps on a cluster (`montecarlo --shard i/n`): the raw
/// per-chunk sums of the contiguous chunk range [n_chunks (i-1)/n, n_chunks i/n) and, in
/// shard 1 only, the Fig 31 traces of the first trace_trials trials (shard 1 simulates
/// those trials even when they lie outside its range). combineMonteCarloShards of all n
/// shards adds the chunks in chunk order, as one process does: the same result bits.
struct MonteCarloShard {
  MonteCarloParams params;
  std::string sensor;  ///< the noise model's name
  int index = 1, count = 1;
  size_t chunk_begin = 0, chunk_end = 0;
  std::vector<double> sums, second;  ///< per chunk of the range, chunk-major (internal layout)
  bool has_traces = false;
  std::vector<std::pair<std::pair<int, int>, QuantileTrace>> traces;
  QuantileTrace optimal_trace;
  std::uint64_t traced_trials = 0;
};
MonteCarloShard simulateMonteCarloShard(const MonteCarloParams& p, const sensor::NoiseModel& model, int index,
                                        int count, StageTimer* timer = nullptr);
/// Combines all shards of one run (any order); throws DataError naming the source of a
/// missing, repeated or mismatched shard. wall_s stays 0.
MonteCarloResult combineMonteCarloShards(const std::vector<MonteCarloShard>& shards,
                                         const std::vector<std::string>& sources);
/// The shard file (kind "probgrasp-montecarlo-shard"); doubles round-trip exactly.
nlohmann::json toJson(const MonteCarloShard& s);
MonteCarloShard monteCarloShardFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace probgrasp::stats
