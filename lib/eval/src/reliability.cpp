// Reliability diagram, Brier score and its decomposition (reliability.hpp).
#include "probgrasp/eval/reliability.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::eval {

size_t reliabilityBin(double f, size_t bins) {
  const double k = std::floor(f * static_cast<double>(bins));
  if (!(k > 0)) return 0;
  return std::min(static_cast<size_t>(k), bins - 1);
}

Reliability computeReliability(const std::vector<double>& forecast, const std::vector<bool>& outcome, size_t bins,
                               const std::string& source) {
  if (forecast.size() != outcome.size()) throwDataError(source, "outcomes", "count differs from the forecasts'");
  if (forecast.empty()) throwDataError(source, "forecasts", "none given");
  if (bins < 1) throwUsageError("bins", "must be at least 1");
  for (size_t i = 0; i < forecast.size(); ++i)
    if (!(forecast[i] >= 0.0 && forecast[i] <= 1.0))
      throwDataError(source, "forecast " + std::to_string(i), "must be a number in [0, 1]");

  Reliability r;
  r.bins.resize(bins);
  std::vector<double> f_sum(bins, 0.0);
  const double N = static_cast<double>(forecast.size());
  double bs = 0, f_all = 0;
  size_t s_all = 0;
  for (size_t i = 0; i < forecast.size(); ++i) {
    const size_t k = reliabilityBin(forecast[i], bins);
    ++r.bins[k].n;
    r.bins[k].successes += outcome[i] ? 1 : 0;
    f_sum[k] += forecast[i];
    const double e = forecast[i] - (outcome[i] ? 1.0 : 0.0);
    bs += e * e;
    f_all += forecast[i];
    s_all += outcome[i] ? 1 : 0;
  }
  BrierDecomposition& d = r.brier;
  d.n = forecast.size();
  d.brier = bs / N;
  d.base_rate = static_cast<double>(s_all) / N;
  d.mean_forecast = f_all / N;
  d.uncertainty = d.base_rate * (1 - d.base_rate);
  for (size_t k = 0; k < bins; ++k) {
    ReliabilityBin& b = r.bins[k];
    b.lo = static_cast<double>(k) / static_cast<double>(bins);
    b.hi = static_cast<double>(k + 1) / static_cast<double>(bins);
    b.observed = wilsonInterval(b.successes, b.n);
    if (b.n == 0) continue;
    const double nk = static_cast<double>(b.n);
    b.mean_forecast = f_sum[k] / nk;
    d.reliability += nk * (b.mean_forecast - b.observed.value) * (b.mean_forecast - b.observed.value);
    d.resolution += nk * (b.observed.value - d.base_rate) * (b.observed.value - d.base_rate);
  }
  double wbv = 0, wbc = 0;  // Stephenson et al. 2008: the terms Murphy's identity drops
  for (size_t i = 0; i < forecast.size(); ++i) {
    const ReliabilityBin& b = r.bins[reliabilityBin(forecast[i], bins)];
    const double df = forecast[i] - b.mean_forecast;
    wbv += df * df;
    wbc += 2 * ((outcome[i] ? 1.0 : 0.0) - b.observed.value) * df;
  }
  d.reliability /= N;
  d.resolution /= N;
  d.within = (wbv - wbc) / N;
  d.auc = rocAuc(forecast, outcome);
  return r;
}

namespace {

/// Mid-ranks (1-based, ties share the mean of their ranks) of `v`.
std::vector<double> midRanks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && v[order[j]] == v[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1 .. j
    for (size_t t = i; t < j; ++t) rank[order[t]] = mid;
    i = j;
  }
  return rank;
}

}  // namespace

double rocAuc(const std::vector<double>& score, const std::vector<bool>& outcome) {
  const std::vector<double> rank = midRanks(score);
  double n1 = 0, rank_sum = 0;
  for (size_t i = 0; i < score.size(); ++i)
    if (outcome[i]) {
      n1 += 1;
      rank_sum += rank[i];
    }
  const double n0 = static_cast<double>(score.size()) - n1;
  if (n1 == 0 || n0 == 0) return 0.5;
  return (rank_sum - n1 * (n1 + 1) / 2) / (n1 * n0);  // Mann-Whitney U / (n1 n0)
}

std::vector<double> rankNormalise(const std::vector<double>& score) {
  std::vector<double> r = midRanks(score);
  const double n = static_cast<double>(score.size());
  for (double& x : r) x = (x - 0.5) / n;
  return r;
}

namespace {

struct Group {
  std::string setup, evaluator, forecast_name;
  std::vector<double> score;
  std::vector<bool> success;
};

std::string stringField(const nlohmann::json& t, const char* key, size_t i) {
  if (!t.contains(key) || !t[key].is_string())
    throwDataError("trial " + std::to_string(i), key, "missing or not a string");
  return t[key].get<std::string>();
}

// The evaluator that chose the grasp, from the keys grasp JSON writes for it
// (lib/grasp grasp_json.cpp: energy for antipodal-energy, cluster_score for cluster,
// p_fc for the probabilistic evaluator).
void evaluatorOf(const nlohmann::json& g, size_t i, std::string& evaluator, std::string& forecast, double& score) {
  const std::string where = "trial " + std::to_string(i);
  auto number = [&](const char* key) {
    if (!g.contains(key) || !g[key].is_number())
      throwDataError(where, std::string("grasp.") + key, "missing or not a number");
    return g[key].get<double>();
  };
  if (g.contains("energy")) {
    evaluator = "antipodal-energy";
    forecast = "rank(1/E_g)";
    score = number("score");
  } else if (g.contains("cluster_score")) {
    evaluator = "cluster";
    forecast = "rank(eq 20)";
    score = number("score");
  } else {
    evaluator = "probabilistic";
    forecast = "P_fc";
    score = number("p_fc");
  }
}

std::string num(double v, int digits = 3) { return fmt::format("{:.{}f}", v, digits); }

}  // namespace

std::string renderReliabilityTable(const std::vector<nlohmann::json>& trials, TableFormat format, size_t bins) {
  if (trials.empty()) throwDataError("trials", "", "no trial lines");
  std::vector<Group> groups;
  std::map<std::pair<std::string, std::string>, size_t> index;
  for (size_t i = 0; i < trials.size(); ++i) {
    const auto& t = trials[i];
    const std::string outcome = stringField(t, "outcome", i);
    if (outcome != "success" && outcome != "failure") continue;  // executed grasps only
    const std::string setup = stringField(t, "setup", i);
    if (!t.contains("grasp") || !t["grasp"].is_object())
      throwDataError("trial " + std::to_string(i), "grasp", "missing for an executed grasp");
    std::string evaluator, forecast;
    double score = 0;
    evaluatorOf(t["grasp"], i, evaluator, forecast, score);
    auto [it, fresh] = index.emplace(std::make_pair(setup, evaluator), groups.size());
    if (fresh) groups.push_back({setup, evaluator, forecast, {}, {}});
    groups[it->second].score.push_back(score);
    groups[it->second].success.push_back(outcome == "success");
  }
  if (groups.empty()) throwDataError("trials", "outcome", "no trial executed a grasp (all abort / no-path)");

  const std::vector<std::string> head = {"Setup",         "Evaluator", "Forecast", "Bin",     "n",
                                         "Mean forecast", "Observed",  "CI low",   "CI high", "Brier",
                                         "REL",           "RES",       "UNC",      "Within",  "AUC"};
  std::vector<std::vector<std::string>> rows;
  for (const Group& g : groups) {
    const std::vector<double> f = g.evaluator == "probabilistic" ? g.score : rankNormalise(g.score);
    const Reliability r = computeReliability(f, g.success, bins, g.setup + " / " + g.evaluator);
    for (const ReliabilityBin& b : r.bins) {
      const bool any = b.n > 0;
      rows.push_back({g.setup, g.evaluator, g.forecast_name, fmt::format("{:.2f}-{:.2f}", b.lo, b.hi),
                      std::to_string(b.n), any ? num(b.mean_forecast) : "n/a", any ? num(b.observed.value) : "n/a",
                      any ? num(b.observed.lo) : "n/a", any ? num(b.observed.hi) : "n/a", "n/a", "n/a", "n/a", "n/a",
                      "n/a", "n/a"});
    }
    const BrierDecomposition& d = r.brier;
    size_t successes = 0;
    for (const ReliabilityBin& b : r.bins) successes += b.successes;
    const Interval base = wilsonInterval(successes, d.n);
    rows.push_back({g.setup, g.evaluator, g.forecast_name, "all", std::to_string(d.n), num(d.mean_forecast),
                    num(d.base_rate), num(base.lo), num(base.hi), num(d.brier, 4), num(d.reliability, 4),
                    num(d.resolution, 4), num(d.uncertainty, 4), num(d.within, 4), num(d.auc)});
  }
  std::string out = renderPlainTable(head, rows, 4, format);
  if (format == TableFormat::Markdown)
    out +=
        "\nExecuted grasps only. Brier = REL - RES + UNC + Within (Murphy 1973; Within = the within-bin terms of "
        "Stephenson et al. 2008). Observed: success frequency with its Wilson 95 % interval. rank(...) forecasts are "
        "the heuristic's scores mapped to (0, 1) by mid-rank within setup and evaluator, not probabilities: read their "
        "RES and AUC, not their REL.\n";
  return out;
}

}  // namespace probgrasp::eval
