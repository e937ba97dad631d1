// The Monte Carlo prior search (3.3.2, eq 57-60): against direct computations with the
// fusion module's own update and with the closed-form inverse-variance estimate (eq 42),
// determinism across thread counts, the Fig 31 traces, configuration.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/stats/montecarlo.hpp"

using namespace probgrasp;
using namespace probgrasp::stats;

namespace {
const sensor::AhnD435Model kD435;

MonteCarloParams small(std::uint64_t trials) {
  MonteCarloParams p;
  p.trials = trials;
  p.trace_cells = {};
  return p;
}

// Linear-interpolation quantile (numpy's default), written out independently.
double quantileOf(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}
}  // namespace

TEST(MonteCarlo, DrawsFollowEq57And58) {
  MonteCarloParams p = small(1);
  const double lo = kD435.sigma(0.2, 0.0), hi = kD435.sigma(1.2, 85.0 * M_PI / 180);
  double mean = 0, sq = 0;
  int n = 0;
  for (std::uint64_t t = 0; t < 2000; ++t) {
    const auto d = drawTrial(p, kD435, t);
    ASSERT_EQ(d.sigma_sq.size(), 60u);
    for (double s2 : d.sigma_sq) {
      EXPECT_EQ(s2, d.sigma_sq[0]);  // per trial: one depth and angle
      EXPECT_GE(std::sqrt(s2), lo);
      EXPECT_LE(std::sqrt(s2), hi);
    }
    for (double x : d.normal) {
      mean += x;
      sq += x * x;
      ++n;
    }
  }
  EXPECT_NEAR(mean / n, 0.0, 0.02);
  EXPECT_NEAR(sq / n, 1.0, 0.02);
  // Same (seed, trial) -> same draws; another trial -> other draws.
  EXPECT_EQ(drawTrial(p, kD435, 7).normal, drawTrial(p, kD435, 7).normal);
  EXPECT_NE(drawTrial(p, kD435, 7).normal, drawTrial(p, kD435, 8).normal);
  p.draw = DrawMode::PerMeasurement;
  const auto d = drawTrial(p, kD435, 3);
  EXPECT_NE(d.sigma_sq[0], d.sigma_sq[1]);  // per measurement: a new depth and angle each time
  // Depth uniform on [0.2, 1.2] (eq 57): with theta = 0 fixed by a tiny theta range, the
  // median sigma is the model at the middle depth 0.7 m.
  p.theta_max_deg = 1e-9;
  std::vector<double> s;
  for (std::uint64_t t = 0; t < 400; ++t)
    for (double s2 : drawTrial(p, kD435, t).sigma_sq) s.push_back(std::sqrt(s2));
  EXPECT_NEAR(quantileOf(s, 0.5), kD435.sigma(0.7, 0.0), 0.02 * kD435.sigma(0.7, 0.0));
}

TEST(MonteCarlo, CellsRunTheFusionModulesUpdate) {
  // Recompute ME and WE (eq 59, 60) of every cell by calling fusion::probabilisticUpdate
  // directly on the trials' draws, in double precision.
  MonteCarloParams p = small(5);
  p.precision = Precision::Double;
  const MonteCarloResult r = runMonteCarlo(p, kD435);
  ASSERT_EQ(r.cells.size(), 81u);
  std::vector<std::vector<double>> xs(81), bs(81), cs(81);
  for (int l = 0; l < 9; ++l)
    for (int m = 0; m < 9; ++m) {
      double me = 0, wnum = 0, wden = 0;
      std::vector<double> x(p.trials, 0.0), b(p.trials, 0.0), cw(p.trials, 0.0);  // per-trial totals over k
      for (int k = 0; k < 5; ++k) {
        double abs_sum = 0, wabs = 0, w = 0;
        for (std::uint64_t n = 0; n < p.trials; ++n) {
          const auto d = drawTrial(p, kD435, n);
          const auto t = measurements(d, p.tauSq(k));
          auto s = fusion::ProbabilisticState<double>::prior(p.tau0Sq(l), p.v0(m));
          for (int i = 0; i < 60; ++i) fusion::probabilisticUpdate(s, t[i], d.sigma_sq[i]);
          abs_sum += std::abs(s.mu);
          wabs += std::abs(s.mu) * std::sqrt(s.W);
          w += std::sqrt(s.W);
          x[n] += std::abs(s.mu) / 5;
          b[n] += std::abs(s.mu) * std::sqrt(s.W);
          cw[n] += std::sqrt(s.W);
        }
        const auto& c = r.cell(l, m);
        EXPECT_NEAR(c.me_k[k], abs_sum / p.trials, 1e-14 * abs_sum) << l << "," << m << " k=" << k;
        EXPECT_NEAR(c.we_k[k], wabs / w, 1e-14 * wabs / w) << l << "," << m << " k=" << k;
        me += abs_sum / p.trials / 5;
        wnum += wabs;
        wden += w;
      }
      EXPECT_NEAR(r.cell(l, m).me, me, 1e-14 * me);
      EXPECT_NEAR(r.cell(l, m).we, wnum / wden, 1e-14 * me);
      // Standard errors: sample standard deviation of the per-trial means over sqrt(N);
      // for the ratio WE the delta method sqrt(sum (b_n - WE c_n)^2) / sum c_n.
      double mx = 0, vx = 0, vr = 0;
      for (double xi : x) mx += xi / p.trials;
      for (double xi : x) vx += (xi - mx) * (xi - mx) / (p.trials - 1);
      for (std::uint64_t n = 0; n < p.trials; ++n) vr += std::pow(b[n] - wnum / wden * cw[n], 2);
      EXPECT_NEAR(r.cell(l, m).me_se, std::sqrt(vx / p.trials), 1e-9 * me);
      EXPECT_NEAR(r.cell(l, m).we_se, std::sqrt(vr) / wden, 1e-9 * me);
      EXPECT_GT(r.cell(l, m).me_se, 0.0);
      xs[l * 9 + m] = x;
      bs[l * 9 + m] = b;
      cs[l * 9 + m] = cw;
      EXPECT_DOUBLE_EQ(r.cell(l, m).tau0_sq, l / 8.0 * 3e-4);
      EXPECT_DOUBLE_EQ(r.cell(l, m).v0, m / 8.0 * 5e-8);
    }
  // Paired standard errors of the differences to the argmin cells.
  const size_t im = r.argmin_me, iw = r.argmin_we;
  for (size_t c = 0; c < 81; ++c) {
    double md = 0, vd = 0, vw = 0;
    const double Ci = std::accumulate(cs[c].begin(), cs[c].end(), 0.0),
                 Cj = std::accumulate(cs[iw].begin(), cs[iw].end(), 0.0);
    for (std::uint64_t n = 0; n < p.trials; ++n) md += (xs[c][n] - xs[im][n]) / p.trials;
    for (std::uint64_t n = 0; n < p.trials; ++n) {
      vd += std::pow(xs[c][n] - xs[im][n] - md, 2) / (p.trials - 1);
      vw += std::pow((bs[c][n] - r.cells[c].we * cs[c][n]) / Ci - (bs[iw][n] - r.cells[iw].we * cs[iw][n]) / Cj, 2);
    }
    EXPECT_NEAR(r.cells[c].me_diff_se, std::sqrt(vd / p.trials), 1e-8 * r.cells[c].me) << c;
    EXPECT_NEAR(r.cells[c].we_diff_se, std::sqrt(vw), 1e-8 * r.cells[c].we) << c;
  }
  EXPECT_EQ(r.cells[im].me_diff_se, 0.0);
  // The argmins are the smallest cells.
  for (const auto& c : r.cells) {
    EXPECT_GE(c.me, r.cells[r.argmin_me].me);
    EXPECT_GE(c.we, r.cells[r.argmin_we].we);
  }
  EXPECT_DOUBLE_EQ(r.updates, 5.0 * 5 * 81 * 60);
}

TEST(MonteCarlo, V0ZeroWithTrueTauIsInverseVarianceWeighting) {
  // tau0_max^2 = tau_max^2 puts tau0_{2k}^2 = tau_k^2; with v0 = 0 tau^2 never moves and
  // Alg 2 is inverse-variance weighting with the known variances, i.e. the optimal
  // estimator. Both are also checked against the batch formula of eq 42.
  for (Precision prec : {Precision::Double, Precision::Float}) {
    MonteCarloParams p = small(400);
    p.precision = prec;
    p.tau0_sq_max_m2 = p.tau_max_m * p.tau_max_m;
    const MonteCarloResult r = runMonteCarlo(p, kD435);
    const double tol = prec == Precision::Double ? 1e-12 : 2e-5;
    for (int k = 0; k < 5; ++k) {
      const auto& c = r.cell(2 * k, 0);
      ASSERT_DOUBLE_EQ(c.tau0_sq, p.tauSq(k));
      EXPECT_NEAR(c.me_k[k], r.optimal.me_k[k], tol * r.optimal.me_k[k]) << "k=" << k;
      EXPECT_NEAR(c.we_k[k], r.optimal.we_k[k], tol * r.optimal.we_k[k]) << "k=" << k;
      // eq 42: mu = sum(t_i / var_i) / sum(1 / var_i), R = sum(1 / var_i).
      double abs_sum = 0, wabs = 0, w = 0;
      for (std::uint64_t n = 0; n < p.trials; ++n) {
        const auto d = drawTrial(p, kD435, n);
        const auto t = measurements(d, p.tauSq(k));
        double num = 0, den = 0;
        for (int i = 0; i < 60; ++i) {
          num += t[i] / (d.sigma_sq[i] + p.tauSq(k));
          den += 1 / (d.sigma_sq[i] + p.tauSq(k));
        }
        abs_sum += std::abs(num / den);
        wabs += std::abs(num / den) * std::sqrt(den);
        w += std::sqrt(den);
      }
      const double tol42 = prec == Precision::Double ? 1e-9 : 1e-4;
      EXPECT_NEAR(r.optimal.me_k[k], abs_sum / p.trials, tol42 * abs_sum / p.trials) << "k=" << k;
      EXPECT_NEAR(r.optimal.we_k[k], wabs / w, tol42 * wabs / w) << "k=" << k;
    }
  }
}

TEST(MonteCarlo, FixedTauOnlyMattersWhenSigmaVaries) {
  // v0 = 0 fixes tau_hat^2 = tau0^2. Per trial sigma is constant within a trial, so every
  // fixed tau0 gives equal weights and mu_hat is the plain mean: ME is the same along the
  // whole v0 = 0 row. Per measurement sigma varies and tau0 = 0 (ignoring tau) is worse
  // than the true tau0 at k = 4.
  MonteCarloParams p = small(400);
  p.precision = Precision::Double;
  p.tau0_sq_max_m2 = p.tau_max_m * p.tau_max_m;
  const MonteCarloResult r = runMonteCarlo(p, kD435);
  for (int l = 1; l < 9; ++l) EXPECT_NEAR(r.cell(l, 0).me, r.cell(0, 0).me, 1e-12 * r.cell(0, 0).me) << l;
  EXPECT_GT(std::abs(r.cell(3, 3).me - r.cell(0, 0).me), 1e-6 * r.cell(0, 0).me);
  p.draw = DrawMode::PerMeasurement;
  const MonteCarloResult q = runMonteCarlo(p, kD435);
  EXPECT_GT(q.cell(0, 0).me_k[4], 1.1 * q.cell(8, 0).me_k[4]);
  EXPECT_NEAR(q.cell(8, 0).me_k[4], q.optimal.me_k[4], 1e-12 * q.optimal.me_k[4]);
}

TEST(MonteCarlo, FloatAgreesWithDouble) {
  MonteCarloParams p = small(300);
  const MonteCarloResult f = runMonteCarlo(p, kD435);
  p.precision = Precision::Double;
  const MonteCarloResult d = runMonteCarlo(p, kD435);
  for (size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(f.cells[c].me, d.cells[c].me, 1e-4 * d.cells[c].me) << c;
    EXPECT_NEAR(f.cells[c].we, d.cells[c].we, 1e-4 * d.cells[c].we) << c;
  }
}

TEST(MonteCarlo, SameResultForAnyThreadCount) {
  MonteCarloParams p = small(1100);  // several chunks, the last one partial
  p.trace_cells = {{3, 3}, {0, 8}};
  p.trace_trials = 600;
  p.draw = DrawMode::PerMeasurement;
  setThreadCount(1);
  const std::string one = toJson(runMonteCarlo(p, kD435)).dump();
  setThreadCount(2);
  const std::string two = toJson(runMonteCarlo(p, kD435)).dump();
  setThreadCount(0);
  EXPECT_EQ(one, two);
  p.seed = 2;
  EXPECT_NE(toJson(runMonteCarlo(p, kD435)).dump(), one);
}

TEST(MonteCarlo, TracesAreThePerStepQuartiles) {
  MonteCarloParams p = small(40);
  p.trace_cells = {{3, 3}};
  p.trace_trials = 31;
  p.precision = Precision::Double;
  const MonteCarloResult r = runMonteCarlo(p, kD435);
  ASSERT_EQ(r.traces.size(), 1u);
  EXPECT_EQ(r.traced_trials, 31u);
  const auto& tr = r.traces[0].second;
  for (int k : {0, 2, 4}) {
    std::vector<std::vector<double>> mu(60), tau(60), opt(60);
    for (std::uint64_t n = 0; n < 31; ++n) {
      const auto d = drawTrial(p, kD435, n);
      const auto t = measurements(d, p.tauSq(k));
      auto s = fusion::ProbabilisticState<double>::prior(p.tau0Sq(3), p.v0(3));
      double num = 0, den = 0;
      for (int i = 0; i < 60; ++i) {
        fusion::probabilisticUpdate(s, t[i], d.sigma_sq[i]);
        mu[i].push_back(s.mu);
        tau[i].push_back(s.tau_sq);
        num += t[i] / (d.sigma_sq[i] + p.tauSq(k));
        den += 1 / (d.sigma_sq[i] + p.tauSq(k));
        opt[i].push_back(num / den);
      }
    }
    for (int i : {0, 1, 30, 59}) {
      for (int q = 0; q < 3; ++q) {
        const double qq = 0.25 * (q + 1);
        // Traces are stored as float: compare to float precision.
        const double m = quantileOf(mu[i], qq), t2 = quantileOf(tau[i], qq), o = quantileOf(opt[i], qq);
        EXPECT_NEAR(tr.mu[k][i][q], m, 1e-6 * std::abs(m) + 1e-12) << "k=" << k << " i=" << i;
        EXPECT_NEAR(tr.tau_sq[k][i][q], t2, 1e-6 * std::abs(t2) + 1e-15) << "k=" << k << " i=" << i;
        EXPECT_NEAR(r.optimal_trace.mu[k][i][q], o, 1e-5 * std::abs(o) + 1e-12) << "k=" << k << " i=" << i;
      }
    }
  }
}

TEST(MonteCarlo, TauHatApproachesTheTrueTauForPositiveV0) {
  // Fig 31: with v0 > 0 the median tau_hat^2 after 60 measurements approaches the true
  // tau^2 from the prior tau0^2 (cell (3,3): tau0^2 = 1.125e-4 m^2 = tau_2^2); with v0 = 0
  // it stays at tau0^2.
  auto medians = [](const MonteCarloResult& r, size_t j, int k, int step) {
    return r.traces[j].second.tau_sq[k][step][1];
  };
  {
    // A sensor with a moderate constant sigma (2 mm): tau is learnable in every trial.
    const sensor::ConstantModel two_mm(0.002);
    MonteCarloParams p = small(2000);
    p.trace_cells = {{3, 3}, {8, 8}, {3, 0}};
    p.trace_trials = 2000;
    const MonteCarloResult r = runMonteCarlo(p, two_mm);
    for (int k = 0; k < 5; ++k) {
      const double truth = p.tauSq(k);
      for (size_t j : {0u, 1u}) {
        const double e60 = std::abs(medians(r, j, k, 59) - truth), e10 = std::abs(medians(r, j, k, 9) - truth);
        EXPECT_LT(e60, 0.15 * p.tau_max_m * p.tau_max_m) << "cell " << j << " k=" << k;
        EXPECT_LT(e60, e10 + 1e-6) << "cell " << j << " k=" << k;  // 1e-6 m^2: 0.4% of tau_max^2
      }
      EXPECT_FLOAT_EQ(medians(r, 2, k, 59), static_cast<float>(p.tau0Sq(3)));
    }
  }
  {
    // The D435 model with a new depth and angle per measurement.
    MonteCarloParams p = small(3000);
    p.draw = DrawMode::PerMeasurement;
    p.trace_cells = {{3, 3}};
    p.trace_trials = 3000;
    const MonteCarloResult r = runMonteCarlo(p, kD435);
    const double tau0 = p.tau0Sq(3);
    for (int k = 0; k < 5; ++k) {
      const double truth = p.tauSq(k), e60 = std::abs(medians(r, 0, k, 59) - truth);
      if (k == 2)
        EXPECT_LT(e60, 0.25 * truth);
      else
        EXPECT_LT(e60, 0.7 * std::abs(tau0 - truth)) << "k=" << k;
    }
  }
  {
    // The D435 model per trial (the default): about half the trials see sigma_z of
    // several centimetres or more (theta beyond ~45 deg), where beta ~ 0 and tau_hat^2
    // rightly stays near the prior, so the median moves towards the truth more slowly.
    MonteCarloParams p = small(3000);
    p.trace_cells = {{3, 3}};
    p.trace_trials = 3000;
    const MonteCarloResult r = runMonteCarlo(p, kD435);
    for (int k : {0, 1, 3, 4}) {
      const double truth = p.tauSq(k), tau0 = p.tau0Sq(3);
      EXPECT_LT(std::abs(medians(r, 0, k, 59) - truth), std::abs(tau0 - truth)) << "k=" << k;
      EXPECT_GT((medians(r, 0, k, 59) - tau0) * (truth - tau0), 0.0) << "k=" << k;
    }
  }
}

TEST(MonteCarlo, ConfigFileHoldsTheDefaultsAndBadInputIsRejected) {
  const std::filesystem::path file = std::filesystem::path(PROBGRASP_SOURCE_DIR) / "configs/montecarlo.yaml";
  ASSERT_TRUE(std::filesystem::exists(file));
  MonteCarloParams p;
  p.trials = 1;
  p.tau_max_m = 0;
  p.trace_cells = {};
  applyMonteCarloConfig(YAML::LoadFile(file.string())["montecarlo"], file.string(), p);
  EXPECT_EQ(toJson(p), toJson(MonteCarloParams{}));

  MonteCarloParams q;
  EXPECT_THROW(applyMonteCarloConfig(YAML::Load("{tau_max: 0.1}"), "x.yaml", q), DataError);
  EXPECT_THROW(applyMonteCarloConfig(YAML::Load("{trials: many}"), "x.yaml", q), DataError);
  EXPECT_THROW(applyMonteCarloConfig(YAML::Load("{trace_cells: [[1, 2, 3]]}"), "x.yaml", q), DataError);
  EXPECT_THROW(applyMonteCarloConfig(YAML::Load("{draw: sometimes}"), "x.yaml", q), UsageError);
  try {
    applyMonteCarloConfig(YAML::Load("{n_tau0: [1]}"), "x.yaml", q);
    ADD_FAILURE();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("n_tau0"), std::string::npos);
  }
  applyMonteCarloConfig(YAML::Load("{draw: per-measurement, trials: 7, trace_cells: [[1, 2]]}"), "x.yaml", q);
  EXPECT_EQ(q.draw, DrawMode::PerMeasurement);
  EXPECT_EQ(q.trials, 7u);
  EXPECT_EQ(q.trace_cells, (std::vector<std::pair<int, int>>{{1, 2}}));

  for (auto bad : {+[](MonteCarloParams& x) { x.z_min_m = 0; }, +[](MonteCarloParams& x) { x.theta_max_deg = 90; },
                   +[](MonteCarloParams& x) { x.n_tau = 1; }, +[](MonteCarloParams& x) { x.trials = 0; },
                   +[](MonteCarloParams& x) {
                     x.trace_cells = {{9, 0}};
                   }}) {
    MonteCarloParams x;
    bad(x);
    EXPECT_THROW(runMonteCarlo(x, kD435), UsageError);
  }
}
