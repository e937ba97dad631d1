// YAML configuration and JSON results of the Monte Carlo prior search.
#include <cmath>
#include <cstdio>
#include <set>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/stats/montecarlo.hpp"

namespace probgrasp::stats {

DrawMode parseDrawMode(const std::string& text, const std::string& field) {
  if (text == "per-trial") return DrawMode::PerTrial;
  if (text == "per-measurement") return DrawMode::PerMeasurement;
  throwUsageError(field, "'" + text + "' is not per-trial or per-measurement");
}

Precision parsePrecision(const std::string& text, const std::string& field) {
  if (text == "float") return Precision::Float;
  if (text == "double") return Precision::Double;
  throwUsageError(field, "'" + text + "' is not float or double");
}

void applyMonteCarloConfig(const YAML::Node& section, const std::string& source, MonteCarloParams& p) {
  if (!section || section.IsNull()) return;
  if (!section.IsMap()) throwDataError(source, "montecarlo", "must be a map of keys");
  static const std::set<std::string> known{
      "z_min_m",   "z_max_m", "theta_max_deg", "measurements", "tau_max_m", "n_tau",       "tau0_sq_max_m2", "n_tau0",
      "v0_max_m4", "n_v0",    "trials",        "draw",         "precision", "trace_cells", "trace_trials",   "sensor"};
  for (const auto& kv : section) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) throwDataError(source, "montecarlo." + key, "unknown key");
  }
  auto get = [&](const char* key, auto& out) {
    if (!section[key]) return;
    using T = std::decay_t<decltype(out)>;
    try {
      out = section[key].as<T>();
    } catch (const YAML::Exception&) {
      throwDataError(source, std::string("montecarlo.") + key, "has the wrong type");
    }
  };
  get("z_min_m", p.z_min_m);
  get("z_max_m", p.z_max_m);
  get("theta_max_deg", p.theta_max_deg);
  get("measurements", p.measurements);
  get("tau_max_m", p.tau_max_m);
  get("n_tau", p.n_tau);
  get("tau0_sq_max_m2", p.tau0_sq_max_m2);
  get("n_tau0", p.n_tau0);
  get("v0_max_m4", p.v0_max_m4);
  get("n_v0", p.n_v0);
  get("trials", p.trials);
  get("trace_trials", p.trace_trials);
  get("sensor", p.sensor);
  std::string text;
  if (section["draw"]) {
    get("draw", text);
    p.draw = parseDrawMode(text, source + ": montecarlo.draw");
  }
  if (section["precision"]) {
    get("precision", text);
    p.precision = parsePrecision(text, source + ": montecarlo.precision");
  }
  if (section["trace_cells"]) {
    std::vector<std::vector<int>> cells;
    get("trace_cells", cells);
    p.trace_cells.clear();
    for (const auto& c : cells) {
      if (c.size() != 2) throwDataError(source, "montecarlo.trace_cells", "each entry must be [l, m]");
      p.trace_cells.emplace_back(c[0], c[1]);
    }
  }
}

nlohmann::json toJson(const MonteCarloParams& p) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& [l, m] : p.trace_cells) cells.push_back({l, m});
  return {{"z_min_m", p.z_min_m},
          {"z_max_m", p.z_max_m},
          {"theta_max_deg", p.theta_max_deg},
          {"measurements", p.measurements},
          {"tau_max_m", p.tau_max_m},
          {"n_tau", p.n_tau},
          {"tau0_sq_max_m2", p.tau0_sq_max_m2},
          {"n_tau0", p.n_tau0},
          {"v0_max_m4", p.v0_max_m4},
          {"n_v0", p.n_v0},
          {"trials", p.trials},
          {"draw", p.draw == DrawMode::PerTrial ? "per-trial" : "per-measurement"},
          {"precision", p.precision == Precision::Float ? "float" : "double"},
          {"trace_cells", cells},
          {"trace_trials", p.trace_trials},
          {"seed", p.seed},
          {"sensor", p.sensor},
          {"random_numbers",
           "common: each trial's draws depend on (seed, trial) only and are shared by all cells "
           "and all tau scenarios"}};
}

namespace {
nlohmann::json cellJson(const MonteCarloCell& c) {
  return {{"l", c.l},
          {"m", c.m},
          {"tau0_sq", c.tau0_sq},
          {"v0", c.v0},
          {"me", c.me},
          {"we", c.we},
          {"we_over_me", c.we / c.me},
          {"me_se", c.me_se},
          {"we_se", c.we_se},
          {"me_diff_se", c.me_diff_se},
          {"we_diff_se", c.we_diff_se},
          {"me_k", c.me_k},
          {"we_k", c.we_k}};
}

nlohmann::json column(const std::vector<std::array<double, 3>>& q, int which) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& x : q) a.push_back(x[which]);
  return a;
}
}  // namespace

nlohmann::json toJson(const MonteCarloResult& r) {
  const auto& p = r.params;
  nlohmann::json j;
  j["command"] = "montecarlo";
  j["parameters"] = toJson(p);
  j["sensor"] = r.sensor;
  nlohmann::json tau_sq = nlohmann::json::array();
  for (int k = 0; k < p.n_tau; ++k) tau_sq.push_back(p.tauSq(k));
  j["tau_sq_scenarios_m2"] = tau_sq;
  j["units"] = {{"me", "m"}, {"we", "m"}, {"tau0_sq", "m^2"}, {"v0", "m^4"}, {"tau_sq", "m^2"}, {"mu", "m"}};
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : r.cells) cells.push_back(cellJson(c));
  j["cells"] = cells;
  nlohmann::json opt = cellJson(r.optimal);
  opt.erase("l");
  opt.erase("m");
  opt.erase("tau0_sq");
  opt.erase("v0");
  opt["what"] = "inverse-variance weighting with the true sigma_i^2 + tau_k^2";
  j["optimal"] = opt;
  const auto& a = r.cells[r.argmin_me];
  const auto& b = r.cells[r.argmin_we];
  // Cells whose difference to the argmin is within two standard errors of that
  // difference (paired over the common random numbers): not separated from the argmin
  // by the sampling.
  auto near = [&](bool use_me) {
    nlohmann::json list = nlohmann::json::array();
    const auto& best = r.cells[use_me ? r.argmin_me : r.argmin_we];
    for (const auto& c : r.cells) {
      const double d = use_me ? c.me - best.me : c.we - best.we, s = use_me ? c.me_diff_se : c.we_diff_se;
      if (d <= 2 * s) list.push_back({c.l, c.m});
    }
    return list;
  };
  j["argmin"] = {{"me",
                  {{"l", a.l},
                   {"m", a.m},
                   {"tau0_sq", a.tau0_sq},
                   {"v0", a.v0},
                   {"me", a.me},
                   {"me_se", a.me_se},
                   {"within_2se", near(true)}}},
                 {"we",
                  {{"l", b.l},
                   {"m", b.m},
                   {"tau0_sq", b.tau0_sq},
                   {"v0", b.v0},
                   {"we", b.we},
                   {"we_se", b.we_se},
                   {"within_2se", near(false)}}}};
  nlohmann::json row = nlohmann::json::array();
  for (int l = 0; l < p.n_tau0; ++l) {
    const auto& c = r.cell(l, 0);
    row.push_back({{"l", l}, {"me", c.me}, {"we", c.we}, {"we_over_me", c.we / c.me}, {"we_gt_me", c.we > c.me}});
  }
  j["v0_zero_row"] = row;
  nlohmann::json traces = nlohmann::json::array();
  for (const auto& [lm, tr] : r.traces) {
    nlohmann::json scen = nlohmann::json::array();
    for (int k = 0; k < p.n_tau; ++k) {
      scen.push_back({{"k", k},
                      {"tau_sq", p.tauSq(k)},
                      {"mu_q25", column(tr.mu[k], 0)},
                      {"mu_median", column(tr.mu[k], 1)},
                      {"mu_q75", column(tr.mu[k], 2)},
                      {"tau_sq_q25", column(tr.tau_sq[k], 0)},
                      {"tau_sq_median", column(tr.tau_sq[k], 1)},
                      {"tau_sq_q75", column(tr.tau_sq[k], 2)},
                      {"optimal_mu_q25", column(r.optimal_trace.mu[k], 0)},
                      {"optimal_mu_median", column(r.optimal_trace.mu[k], 1)},
                      {"optimal_mu_q75", column(r.optimal_trace.mu[k], 2)}});
    }
    traces.push_back({{"l", lm.first},
                      {"m", lm.second},
                      {"tau0_sq", p.tau0Sq(lm.first)},
                      {"v0", p.v0(lm.second)},
                      {"scenarios", scen}});
  }
  j["traces"] = traces;
  j["traced_trials"] = r.traced_trials;
  j["updates"] = r.updates;
  return j;
}

}  // namespace probgrasp::stats

namespace probgrasp::stats {
namespace {
template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& source, const std::string& prefix) {
  if (!j.is_object() || !j.contains(key)) throwDataError(source, prefix + key, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throwDataError(source, prefix + key, "has the wrong type");
  }
}

nlohmann::json traceJson(const QuantileTrace& t) { return {{"mu", t.mu}, {"tau_sq", t.tau_sq}}; }

QuantileTrace traceFromJson(const nlohmann::json& j, const std::string& source) {
  QuantileTrace t;
  t.mu = field<decltype(t.mu)>(j, "mu", source, "traces.");
  t.tau_sq = field<decltype(t.tau_sq)>(j, "tau_sq", source, "traces.");
  return t;
}
}  // namespace

MonteCarloParams monteCarloParamsFromJson(const nlohmann::json& j, const std::string& source) {
  const std::string pre = "parameters.";
  MonteCarloParams p;
  p.z_min_m = field<double>(j, "z_min_m", source, pre);
  p.z_max_m = field<double>(j, "z_max_m", source, pre);
  p.theta_max_deg = field<double>(j, "theta_max_deg", source, pre);
  p.measurements = field<int>(j, "measurements", source, pre);
  p.tau_max_m = field<double>(j, "tau_max_m", source, pre);
  p.n_tau = field<int>(j, "n_tau", source, pre);
  p.tau0_sq_max_m2 = field<double>(j, "tau0_sq_max_m2", source, pre);
  p.n_tau0 = field<int>(j, "n_tau0", source, pre);
  p.v0_max_m4 = field<double>(j, "v0_max_m4", source, pre);
  p.n_v0 = field<int>(j, "n_v0", source, pre);
  p.trials = field<std::uint64_t>(j, "trials", source, pre);
  p.draw = parseDrawMode(field<std::string>(j, "draw", source, pre), source + ": parameters.draw");
  p.precision = parsePrecision(field<std::string>(j, "precision", source, pre), source + ": parameters.precision");
  p.trace_cells.clear();
  for (const auto& c : field<std::vector<std::vector<int>>>(j, "trace_cells", source, pre)) {
    if (c.size() != 2) throwDataError(source, "parameters.trace_cells", "each entry must be [l, m]");
    p.trace_cells.emplace_back(c[0], c[1]);
  }
  p.trace_trials = field<std::uint64_t>(j, "trace_trials", source, pre);
  p.seed = field<std::uint64_t>(j, "seed", source, pre);
  p.sensor = field<std::string>(j, "sensor", source, pre);
  try {
    p.validate();
  } catch (const std::exception& e) {
    throwDataError(source, "parameters", e.what());
  }
  return p;
}

nlohmann::json toJson(const MonteCarloShard& s) {
  nlohmann::json traces = nlohmann::json::array();
  for (const auto& [lm, t] : s.traces) traces.push_back({{"l", lm.first}, {"m", lm.second}, {"trace", traceJson(t)}});
  const size_t n = s.chunk_end - s.chunk_begin;
  const size_t per = n ? s.sums.size() / n : 0, per2 = n ? s.second.size() / n : 0;
  nlohmann::json sums = nlohmann::json::array(), second = nlohmann::json::array();
  for (size_t c = 0; c < n; ++c) {
    sums.push_back(std::vector<double>(s.sums.begin() + c * per, s.sums.begin() + (c + 1) * per));
    second.push_back(std::vector<double>(s.second.begin() + c * per2, s.second.begin() + (c + 1) * per2));
  }
  nlohmann::json j = {{"kind", "probgrasp-montecarlo-shard"},
                      {"parameters", toJson(s.params)},
                      {"sensor_name", s.sensor},
                      {"shard", std::to_string(s.index) + "/" + std::to_string(s.count)},
                      {"chunk_trials", 1000},
                      {"chunks", {s.chunk_begin, s.chunk_end}},
                      {"sums", sums},
                      {"second_moments", second}};
  if (s.has_traces) {
    j["traces"] = traces;
    j["optimal_trace"] = traceJson(s.optimal_trace);
    j["traced_trials"] = s.traced_trials;
  }
  return j;
}

MonteCarloShard monteCarloShardFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || j.value("kind", "") != "probgrasp-montecarlo-shard")
    throwDataError(source, "kind", "not a `probgrasp montecarlo --shard` file");
  MonteCarloShard s;
  s.params = monteCarloParamsFromJson(field<nlohmann::json>(j, "parameters", source, ""), source);
  s.sensor = field<std::string>(j, "sensor_name", source, "");
  const auto shard = field<std::string>(j, "shard", source, "");
  if (std::sscanf(shard.c_str(), "%d/%d", &s.index, &s.count) != 2 || s.count < 1 || s.index < 1 || s.index > s.count)
    throwDataError(source, "shard", "'" + shard + "' is not i/n");
  const auto chunks = field<std::vector<size_t>>(j, "chunks", source, "");
  if (chunks.size() != 2 || chunks[1] < chunks[0] || chunks[1] > monteCarloChunks(s.params))
    throwDataError(source, "chunks", "must be [begin, end] within the run's chunks");
  s.chunk_begin = chunks[0];
  s.chunk_end = chunks[1];
  const auto sums = field<std::vector<std::vector<double>>>(j, "sums", source, "");
  const auto second = field<std::vector<std::vector<double>>>(j, "second_moments", source, "");
  if (sums.size() != s.chunk_end - s.chunk_begin || second.size() != sums.size())
    throwDataError(source, "sums", "one entry per chunk expected");
  for (const auto& c : sums) s.sums.insert(s.sums.end(), c.begin(), c.end());
  for (const auto& c : second) s.second.insert(s.second.end(), c.begin(), c.end());
  if (j.contains("traces")) {
    s.has_traces = true;
    for (const auto& t : j.at("traces"))
      s.traces.push_back({{field<int>(t, "l", source, "traces."), field<int>(t, "m", source, "traces.")},
                          traceFromJson(field<nlohmann::json>(t, "trace", source, "traces."), source)});
    s.optimal_trace = traceFromJson(field<nlohmann::json>(j, "optimal_trace", source, ""), source);
    s.traced_trials = field<std::uint64_t>(j, "traced_trials", source, "");
  }
  return s;
}

}  // namespace probgrasp::stats
