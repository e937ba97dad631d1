// Monte Carlo grid search for (tau0^2, v0): thesis 3.3.2, eq 57-60, Table 6, Fig 29-31.
#include "probgrasp/stats/montecarlo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "montecarlo_kernel.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "quantiles.hpp"

namespace probgrasp::stats {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr size_t kChunkTrials = 1000;  // fixed split: results do not depend on the thread count
constexpr size_t kLanes = 8;           // cell arrays padded to a multiple of one AVX register of floats

// Per chunk, over its trials, the cross products of the per-trial totals over k of every
// cell and the optimal estimator (index nc): a = sum_k |mu|, b = sum_k |mu| sqrt(W),
// c = sum_k sqrt(W). Matrices AA, BB, BC, CC ((nc+1)^2 each, row-major, BC_ij = sum
// b_i c_j) give the standard errors of every cell and of every difference between two
// cells (trials are independent; the cells and scenarios of one trial share its draws).
constexpr size_t kMatrices = 4;

// Simulates the chunks [chunk_begin, chunk_end) into `sums` / `second` (one slot per
// chunk of the range) and, when trace_n > 0, the first trace_n trials into the traces
// (also when their chunks lie outside the range: shard 1 of a sharded run traces them).
template <typename Real>
void simulate(const MonteCarloParams& p, const sensor::NoiseModel& model, const std::vector<int>& trace_idx,
              size_t trace_n, size_t chunk_begin, size_t chunk_end, std::vector<double>& sums,
              std::vector<double>& second, std::vector<float>& trace, std::vector<float>& opt_trace) {
  const int K = p.n_tau, M = p.measurements;
  const size_t nc = static_cast<size_t>(p.n_tau0) * static_cast<size_t>(p.n_v0);
  const size_t npad = (nc + kLanes - 1) / kLanes * kLanes;
  const size_t per_k =
      (nc + 1) * 3;  // per cell and for the optimal estimator (last): sums of |mu|, |mu| sqrt(W), sqrt(W)
  std::vector<Real> tau0(npad), v0(npad);
  for (size_t c = 0; c < npad; ++c) {
    const size_t cc = c < nc ? c : 0;  // padding lanes repeat cell 0 and are ignored
    tau0[c] = static_cast<Real>(p.tau0Sq(static_cast<int>(cc / p.n_v0)));
    v0[c] = static_cast<Real>(p.v0(static_cast<int>(cc % p.n_v0)));
  }
  const size_t n_chunks = chunk_end - chunk_begin;
  sums.assign(n_chunks * K * per_k, 0.0);
  const size_t n1 = nc + 1, mat = n1 * n1;
  second.assign(n_chunks * kMatrices * mat, 0.0);
  const int n_trace = static_cast<int>(trace_idx.size());
  trace.assign(static_cast<size_t>(n_trace) * K * M * 2 * trace_n, 0.0f);
  opt_trace.assign(static_cast<size_t>(K) * M * trace_n, 0.0f);

  // The chunks to run: the range, then the traced chunks outside it.
  std::vector<size_t> work;
  for (size_t c = chunk_begin; c < chunk_end; ++c) work.push_back(c);
  for (size_t c = 0; c * kChunkTrials < trace_n; ++c)
    if (c < chunk_begin || c >= chunk_end) work.push_back(c);
  std::vector<double> scratch_sums(work.size() * K * per_k), scratch_second(work.size() * kMatrices * mat);
  parallelForChunks(work.size(), 1, [&](size_t wb, size_t we) {
    for (size_t slot = wb; slot < we; ++slot) {
      const size_t chunk = work[slot];
      const bool owned = chunk >= chunk_begin && chunk < chunk_end;
      const size_t b = chunk * kChunkTrials;
      const size_t e = owned ? std::min<size_t>(p.trials, b + kChunkTrials) : std::min(trace_n, b + kChunkTrials);
      std::vector<Real> mu(npad), tau(npad), v(npad), W(npad), t(M), s2(M);
      std::vector<Real> trace_local(static_cast<size_t>(n_trace) * M * 2);
      // A traced chunk outside the range accumulates into scratch that is dropped.
      double* acc = owned ? sums.data() + (chunk - chunk_begin) * K * per_k : scratch_sums.data() + slot * K * per_k;
      double* acc2 = owned ? second.data() + (chunk - chunk_begin) * kMatrices * mat
                           : scratch_second.data() + slot * kMatrices * mat;
      std::vector<double> trial_tot((nc + 1) * 3);
      for (size_t n = b; n < e; ++n) {
        const TrialDraws d = drawTrial(p, model, n);
        const bool traced = n < trace_n;
        std::fill(trial_tot.begin(), trial_tot.end(), 0.0);
        for (int k = 0; k < K; ++k) {
          const double tk = p.tauSq(k);
          for (int i = 0; i < M; ++i) {
            s2[i] = static_cast<Real>(d.sigma_sq[i]);
            t[i] = static_cast<Real>(d.normal[i] * std::sqrt(d.sigma_sq[i] + tk));
          }
          detail::fuseSweep(mu.data(), tau.data(), v.data(), W.data(), tau0.data(), v0.data(), npad, t.data(),
                            s2.data(), M, trace_idx.data(), n_trace, traced ? trace_local.data() : nullptr);
          double* a = acc + k * per_k;
          for (size_t c = 0; c < nc; ++c) {
            const double am = std::abs(static_cast<double>(mu[c])), w = std::sqrt(static_cast<double>(W[c]));
            a[3 * c] += am;
            a[3 * c + 1] += am * w;
            a[3 * c + 2] += w;
            trial_tot[3 * c] += am;
            trial_tot[3 * c + 1] += am * w;
            trial_tot[3 * c + 2] += w;
          }
          // The optimal estimator: inverse-variance weighting with the true sigma_i^2 + tau_k^2.
          Real mo = 0, wo = 0;
          for (int i = 0; i < M; ++i) {
            fusion::inverseVarianceUpdate(mo, wo, t[i], static_cast<Real>(d.sigma_sq[i] + tk));
            if (traced) opt_trace[(static_cast<size_t>(k) * M + i) * trace_n + n] = static_cast<float>(mo);
          }
          const double am = std::abs(static_cast<double>(mo)), w = std::sqrt(static_cast<double>(wo));
          a[3 * nc] += am;
          a[3 * nc + 1] += am * w;
          a[3 * nc + 2] += w;
          trial_tot[3 * nc] += am;
          trial_tot[3 * nc + 1] += am * w;
          trial_tot[3 * nc + 2] += w;
          if (traced) {
            for (int j = 0; j < n_trace; ++j)
              for (int i = 0; i < M; ++i)
                for (int q = 0; q < 2; ++q)
                  trace[((((static_cast<size_t>(j) * K + k) * M + i) * 2 + q) * trace_n) + n] =
                      static_cast<float>(trace_local[(static_cast<size_t>(j) * M + i) * 2 + q]);
          }
        }
        for (size_t i = 0; i < n1; ++i) {
          const double ai = trial_tot[3 * i], bi = trial_tot[3 * i + 1], ci = trial_tot[3 * i + 2];
          double* aa = acc2 + i * n1;
          double* bb = aa + mat;
          double* bc = bb + mat;
          double* cc = bc + mat;
          for (size_t j = 0; j < n1; ++j) {
            aa[j] += ai * trial_tot[3 * j];
            bb[j] += bi * trial_tot[3 * j + 1];
            bc[j] += bi * trial_tot[3 * j + 2];
            cc[j] += ci * trial_tot[3 * j + 2];
          }
        }
      }
    }
  });
}

struct CellSums : MonteCarloCell {
  double den = 0;  // sum over k and n of sqrt(W)
};

CellSums makeCell(int l, int m, double tau0_sq, double v0, const std::vector<double>& total, size_t index, int K,
                  size_t per_k, double trials) {
  CellSums cell;
  cell.l = l;
  cell.m = m;
  cell.tau0_sq = tau0_sq;
  cell.v0 = v0;
  double me = 0, wnum = 0, wden = 0;
  for (int k = 0; k < K; ++k) {
    const double* a = total.data() + k * per_k + 3 * index;
    cell.me_k.push_back(a[0] / trials);
    cell.we_k.push_back(a[1] / a[2]);
    me += a[0] / trials;
    wnum += a[1];
    wden += a[2];
  }
  cell.me = me / K;       // eq 59: sum over k and n divided by N |K|
  cell.we = wnum / wden;  // eq 60: both sums run over k and n
  cell.den = wden;
  return cell;
}

// Standard errors over the N independent trials from the cross-product matrices, for
// cell i alone (j < 0) or for the difference cell i - cell j. ME is the mean of
// x_n = a_n / K; WE = sum b_n / sum c_n is a ratio (delta method: its influence terms
// are u_n = (b_n - WE c_n) / sum c).
struct SeInput {
  const std::vector<double>* m;
  size_t n1;
  int K;
  double N;
  const std::vector<CellSums>* cells;  // cells plus the optimal estimator last
};

double meSe(const SeInput& in, size_t i, long j) {
  const auto& M = *in.m;
  auto aa = [&](size_t x, size_t y) { return M[x * in.n1 + y] / (static_cast<double>(in.K) * in.K); };
  double sum_sq, mean;
  if (j < 0) {
    sum_sq = aa(i, i);
    mean = (*in.cells)[i].me;
  } else {
    sum_sq = aa(i, i) - 2 * aa(i, j) + aa(j, j);
    mean = (*in.cells)[i].me - (*in.cells)[j].me;
  }
  if (in.N < 2) return 0.0;
  return std::sqrt(std::max(0.0, (sum_sq - in.N * mean * mean) / (in.N - 1)) / in.N);
}

double weSe(const SeInput& in, size_t i, long j) {
  const auto& M = *in.m;
  const size_t mat = in.n1 * in.n1;
  auto bb = [&](size_t x, size_t y) { return M[mat + x * in.n1 + y]; };
  auto bc = [&](size_t x, size_t y) { return M[2 * mat + x * in.n1 + y]; };
  auto cc = [&](size_t x, size_t y) { return M[3 * mat + x * in.n1 + y]; };
  const auto& ci = (*in.cells)[i];
  auto uu = [&](size_t x, size_t y) {  // sum_n u_x u_y * C_x * C_y
    const double rx = (*in.cells)[x].we, ry = (*in.cells)[y].we;
    return bb(x, y) - ry * bc(x, y) - rx * bc(y, x) + rx * ry * cc(x, y);
  };
  double s = uu(i, i) / (ci.den * ci.den);
  if (j >= 0) {
    const auto& cj = (*in.cells)[j];
    s += uu(j, j) / (cj.den * cj.den) - 2 * uu(i, j) / (ci.den * cj.den);
  }
  return std::sqrt(std::max(0.0, s));
}

std::vector<std::array<double, 3>> quartilesPerStep(const float* base, int M, size_t stride_step, size_t n) {
  std::vector<std::array<double, 3>> out(M);
  std::vector<float> buf(n);
  for (int i = 0; i < M; ++i) {
    std::copy(base + i * stride_step, base + i * stride_step + n, buf.begin());
    out[i] = detail::quartiles(buf);
  }
  return out;
}

}  // namespace

void MonteCarloParams::validate() const {
  auto need = [](bool ok, const char* field, const std::string& what) {
    if (!ok) throwUsageError(field, what);
  };
  need(std::isfinite(z_min_m) && z_min_m > 0, "z_min_m", "must be > 0");
  need(std::isfinite(z_max_m) && z_max_m > z_min_m, "z_max_m", "must be > z_min_m");
  need(std::isfinite(theta_max_deg) && theta_max_deg > 0 && theta_max_deg < 90, "theta_max_deg", "must be in (0, 90)");
  need(measurements >= 1 && measurements <= 100000, "measurements", "must be in [1, 100000]");
  need(std::isfinite(tau_max_m) && tau_max_m >= 0, "tau_max_m", "must be >= 0");
  need(n_tau >= 2 && n_tau <= 100, "n_tau", "must be in [2, 100]");
  need(std::isfinite(tau0_sq_max_m2) && tau0_sq_max_m2 >= 0, "tau0_sq_max_m2", "must be >= 0");
  need(n_tau0 >= 2 && n_tau0 <= 1000, "n_tau0", "must be in [2, 1000]");
  need(std::isfinite(v0_max_m4) && v0_max_m4 >= 0, "v0_max_m4", "must be >= 0");
  need(n_v0 >= 2 && n_v0 <= 1000, "n_v0", "must be in [2, 1000]");
  need(trials >= 1, "trials", "must be >= 1");
  for (const auto& [l, m] : trace_cells)
    need(l >= 0 && l < n_tau0 && m >= 0 && m < n_v0, "trace_cells",
         "cell (" + std::to_string(l) + "," + std::to_string(m) + ") is outside the " + std::to_string(n_tau0) + " x " +
             std::to_string(n_v0) + " grid");
  const double trace_bytes = static_cast<double>(trace_cells.size()) * n_tau * measurements * 2.0 * 4.0 *
                             static_cast<double>(std::min(trace_trials, trials));
  need(trace_bytes < 4e9, "trace_trials", "the traces would need more than 4 GB; lower trace_trials");
}

double MonteCarloParams::tauSq(int k) const { return static_cast<double>(k) / (n_tau - 1) * tau_max_m * tau_max_m; }
double MonteCarloParams::tau0Sq(int l) const { return static_cast<double>(l) / (n_tau0 - 1) * tau0_sq_max_m2; }
double MonteCarloParams::v0(int m) const { return static_cast<double>(m) / (n_v0 - 1) * v0_max_m4; }

TrialDraws drawTrial(const MonteCarloParams& p, const sensor::NoiseModel& model, std::uint64_t trial) {
  Rng rng = makeRng(p.seed, trial);
  const double theta_max = p.theta_max_deg * kDegToRad;
  TrialDraws d;
  d.sigma_sq.resize(p.measurements);
  d.normal.resize(p.measurements);
  if (p.draw == DrawMode::PerTrial) {                     // a static camera: one depth and angle per trial
    const double z = uniform(rng, p.z_min_m, p.z_max_m);  // eq 57
    const double theta = uniform(rng, 0.0, theta_max);    // eq 58
    const double s = model.sigma(z, theta);
    std::fill(d.sigma_sq.begin(), d.sigma_sq.end(), s * s);
    for (auto& x : d.normal) x = standardNormal(rng);
  } else {  // a moving camera: a new depth and angle for every measurement
    for (int i = 0; i < p.measurements; ++i) {
      const double z = uniform(rng, p.z_min_m, p.z_max_m);
      const double theta = uniform(rng, 0.0, theta_max);
      const double s = model.sigma(z, theta);
      d.sigma_sq[i] = s * s;
      d.normal[i] = standardNormal(rng);
    }
  }
  return d;
}

std::vector<double> measurements(const TrialDraws& d, double tau_sq) {
  std::vector<double> t(d.normal.size());
  for (size_t i = 0; i < t.size(); ++i) t[i] = d.normal[i] * std::sqrt(d.sigma_sq[i] + tau_sq);
  return t;
}

size_t monteCarloChunks(const MonteCarloParams& p) { return (p.trials + kChunkTrials - 1) / kChunkTrials; }

MonteCarloShard simulateMonteCarloShard(const MonteCarloParams& p, const sensor::NoiseModel& model, int index,
                                        int count, StageTimer* timer) {
  p.validate();
  if (count < 1 || index < 1 || index > count) throwUsageError("shard", "need 1 <= i <= n");
  const size_t n_chunks = monteCarloChunks(p);
  MonteCarloShard s;
  s.params = p;
  s.sensor = model.name();
  s.index = index;
  s.count = count;
  s.chunk_begin = n_chunks * static_cast<size_t>(index - 1) / static_cast<size_t>(count);
  s.chunk_end = n_chunks * static_cast<size_t>(index) / static_cast<size_t>(count);
  const int K = p.n_tau, M = p.measurements;
  std::vector<int> trace_idx;
  for (const auto& [l, m] : p.trace_cells) trace_idx.push_back(l * p.n_v0 + m);
  // Shard 1 traces the first trials (Fig 31) for the whole run.
  const size_t trace_n = index == 1 ? static_cast<size_t>(std::min(p.trace_trials, p.trials)) : 0;
  std::vector<float> trace, opt_trace;
  {
    std::optional<StageTimer::Scope> scope;
    if (timer) scope.emplace(timer, "montecarlo.simulate");
    if (p.precision == Precision::Float)
      simulate<float>(p, model, trace_idx, trace_n, s.chunk_begin, s.chunk_end, s.sums, s.second, trace, opt_trace);
    else
      simulate<double>(p, model, trace_idx, trace_n, s.chunk_begin, s.chunk_end, s.sums, s.second, trace, opt_trace);
  }
  if (index != 1) return s;
  std::optional<StageTimer::Scope> scope;
  if (timer) scope.emplace(timer, "montecarlo.quantiles");
  s.has_traces = true;
  s.traced_trials = trace_n;
  const int n_trace = static_cast<int>(trace_idx.size());
  s.traces.resize(n_trace);
  for (int j = 0; j < n_trace; ++j) {
    s.traces[j].first = p.trace_cells[j];
    s.traces[j].second.mu.resize(K);
    s.traces[j].second.tau_sq.resize(K);
  }
  s.optimal_trace.mu.resize(K);
  // One job per (trace, k) plus one per k for the optimal estimator.
  const size_t jobs = static_cast<size_t>(n_trace + 1) * K;
  parallelForChunks(jobs, 1, [&](size_t b, size_t e) {
    for (size_t job = b; job < e; ++job) {
      const int j = static_cast<int>(job / K), k = static_cast<int>(job % K);
      if (j < n_trace) {
        const float* base = trace.data() + ((static_cast<size_t>(j) * K + k) * M) * 2 * trace_n;
        s.traces[j].second.mu[k] = quartilesPerStep(base, M, 2 * trace_n, trace_n);
        s.traces[j].second.tau_sq[k] = quartilesPerStep(base + trace_n, M, 2 * trace_n, trace_n);
      } else {
        s.optimal_trace.mu[k] =
            quartilesPerStep(opt_trace.data() + static_cast<size_t>(k) * M * trace_n, M, trace_n, trace_n);
      }
    }
  });
  return s;
}

MonteCarloResult runMonteCarlo(const MonteCarloParams& p, const sensor::NoiseModel& model, StageTimer* timer) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<MonteCarloShard> one;
  one.push_back(simulateMonteCarloShard(p, model, 1, 1, timer));
  MonteCarloResult r = combineMonteCarloShards(one, {"this run"});
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

MonteCarloResult combineMonteCarloShards(const std::vector<MonteCarloShard>& shards,
                                         const std::vector<std::string>& sources) {
  if (shards.empty()) throwUsageError("SHARD", "no montecarlo shards to combine");
  const MonteCarloParams& p = shards.front().params;
  const int count = shards.front().count;
  const auto source = [&](size_t i) { return i < sources.size() ? sources[i] : "shard " + std::to_string(i + 1); };
  std::vector<const MonteCarloShard*> by_index(static_cast<size_t>(count), nullptr);
  for (size_t i = 0; i < shards.size(); ++i) {
    const auto& s = shards[i];
    if (s.count != count || s.index < 1 || s.index > count)
      throwDataError(source(i), "shard", "is not one of " + std::to_string(count) + " shards like " + source(0));
    if (toJson(s.params) != toJson(p) || s.sensor != shards.front().sensor)
      throwDataError(source(i), "parameters", "differ from those of " + source(0));
    if (by_index[s.index - 1])
      throwDataError(source(i), "shard", "shard " + std::to_string(s.index) + " is given twice");
    by_index[s.index - 1] = &s;
  }
  for (int i = 0; i < count; ++i)
    if (!by_index[i])
      throwDataError(source(0), "shard",
                     "shard " + std::to_string(i + 1) + "/" + std::to_string(count) + " is missing");
  const int K = p.n_tau, M = p.measurements;
  const size_t nc = static_cast<size_t>(p.n_tau0) * static_cast<size_t>(p.n_v0);
  const size_t per_k = (nc + 1) * 3;
  const size_t n1 = nc + 1;
  // Every chunk's sums in chunk order: shard i holds the contiguous range after shard i-1.
  std::vector<double> sums, second;
  size_t next_chunk = 0;
  for (const auto* s : by_index) {
    if (s->chunk_begin != next_chunk || s->chunk_end < s->chunk_begin ||
        s->sums.size() != (s->chunk_end - s->chunk_begin) * K * per_k ||
        s->second.size() != (s->chunk_end - s->chunk_begin) * kMatrices * n1 * n1)
      throwDataError("shard " + std::to_string(s->index), "chunks", "do not continue the previous shard's range");
    sums.insert(sums.end(), s->sums.begin(), s->sums.end());
    second.insert(second.end(), s->second.begin(), s->second.end());
    next_chunk = s->chunk_end;
  }
  if (next_chunk != monteCarloChunks(p)) throwDataError(source(0), "chunks", "the shards do not cover every trial");
  const MonteCarloShard& first = *by_index[0];
  if (!first.has_traces) throwDataError(source(0), "traces", "shard 1 holds no traces");

  // Combine the chunks in chunk order (deterministic for any thread count).
  std::vector<double> total(K * per_k, 0.0);
  const size_t n_chunks = sums.size() / (K * per_k);
  for (size_t ch = 0; ch < n_chunks; ++ch)
    for (size_t i = 0; i < total.size(); ++i) total[i] += sums[ch * K * per_k + i];
  std::vector<double> total2(kMatrices * n1 * n1, 0.0);
  for (size_t ch = 0; ch < n_chunks; ++ch)
    for (size_t i = 0; i < total2.size(); ++i) total2[i] += second[ch * total2.size() + i];

  MonteCarloResult r;
  r.params = p;
  r.sensor = first.sensor;
  const double N = static_cast<double>(p.trials);
  std::vector<CellSums> sums_cells;
  for (int l = 0; l < p.n_tau0; ++l)
    for (int m = 0; m < p.n_v0; ++m)
      sums_cells.push_back(
          makeCell(l, m, p.tau0Sq(l), p.v0(m), total, static_cast<size_t>(l * p.n_v0 + m), K, per_k, N));
  sums_cells.push_back(makeCell(-1, -1, 0.0, 0.0, total, nc, K, per_k, N));
  for (size_t c = 1; c < nc; ++c) {
    if (sums_cells[c].me < sums_cells[r.argmin_me].me) r.argmin_me = c;
    if (sums_cells[c].we < sums_cells[r.argmin_we].we) r.argmin_we = c;
  }
  const SeInput se{&total2, n1, K, N, &sums_cells};
  for (size_t c = 0; c <= nc; ++c) {
    MonteCarloCell cell = sums_cells[c];
    cell.me_se = meSe(se, c, -1);
    cell.we_se = weSe(se, c, -1);
    cell.me_diff_se = meSe(se, c, static_cast<long>(r.argmin_me));
    cell.we_diff_se = weSe(se, c, static_cast<long>(r.argmin_we));
    if (c < nc)
      r.cells.push_back(cell);
    else
      r.optimal = cell;
  }
  r.updates = N * K * static_cast<double>(nc) * M;
  r.traced_trials = first.traced_trials;
  r.traces = first.traces;
  r.optimal_trace = first.optimal_trace;
  return r;
}

}  // namespace probgrasp::stats
