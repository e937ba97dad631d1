// `probgrasp sim` trials (a Table 10 analogue: outcomes and means per setup and policy)
// and the `probgrasp fuse` summary.
#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "builder.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::report {

// Fig 50: per policy and stage, the five-number summary of the trials' total stage times
// (wall.stage_total_ms; whiskers at min / max). Quantiles interpolate linearly between
// order statistics (numpy's default), q = (n - 1) p.
namespace {
nlohmann::json stageTimeBoxes(const nlohmann::json& trials) {
  std::map<std::string, std::map<std::string, std::vector<double>>> times;  // policy -> stage -> ms
  for (const auto& t : trials) {
    if (!t.contains("wall") || !t["wall"].is_object() || !t["wall"].contains("stage_total_ms")) continue;
    const auto& st = t["wall"]["stage_total_ms"];
    if (!st.is_object()) continue;
    for (auto it = st.begin(); it != st.end(); ++it)
      if (it.value().is_number()) times[t.value("policy", "")][it.key()].push_back(it.value().get<double>());
  }
  nlohmann::json out = nlohmann::json::array();
  for (auto& [policy, stages] : times)
    for (auto& [stage, v] : stages) {
      std::sort(v.begin(), v.end());
      const auto q = [&v](double p) {
        const double x = p * static_cast<double>(v.size() - 1);
        const size_t i = static_cast<size_t>(x);
        return i + 1 < v.size() ? v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
      };
      out.push_back({{"policy", policy},
                     {"stage", stage},
                     {"n", v.size()},
                     {"min_ms", v.front()},
                     {"q25_ms", q(0.25)},
                     {"median_ms", q(0.5)},
                     {"q75_ms", q(0.75)},
                     {"max_ms", v.back()}});
    }
  return out;
}
}  // namespace

void addSimSection(const DetectedInput& in, ReportBuilder& b) {
  auto& s = b.addSection("sim", in.source, "Closed-loop grasping simulation (thesis 5.4, Table 10 analogue)");
  // Groups by (setup, policy); outcome counts; the mean of every numeric top-level field.
  struct Group {
    size_t n = 0;
    std::map<std::string, size_t> outcomes;
    std::map<std::string, std::pair<double, size_t>> sums;
  };
  std::map<std::pair<std::string, std::string>, Group> groups;
  std::set<std::string> outcomes, numeric;
  for (const auto& t : in.json) {
    const auto key = std::make_pair(t.value("setup", ""), t.value("policy", ""));
    Group& g = groups[key];
    ++g.n;
    const std::string o = t["outcome"].is_string() ? t["outcome"].get<std::string>() : t["outcome"].dump();
    ++g.outcomes[o];
    outcomes.insert(o);
    for (auto it = t.begin(); it != t.end(); ++it) {
      if (!it.value().is_number() || it.key() == "seed" || it.key() == "scene_seed" || it.key() == "trial") continue;
      numeric.insert(it.key());
      auto& [sum, n] = g.sums[it.key()];
      sum += it.value().get<double>();
      ++n;
    }
  }
  nlohmann::json columns = {"setup", "policy", "trials"};
  for (const auto& o : outcomes) columns.push_back(o + "_pct");
  for (const auto& k : numeric) columns.push_back("mean " + k);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [key, g] : groups) {
    nlohmann::json row = {key.first, key.second, g.n};
    for (const auto& o : outcomes)
      row.push_back(100.0 * static_cast<double>(g.outcomes.count(o) ? g.outcomes.at(o) : 0) / static_cast<double>(g.n));
    for (const auto& k : numeric) {
      const auto it = g.sums.find(k);
      row.push_back(it == g.sums.end() ? nlohmann::json(nullptr)
                                       : nlohmann::json(it->second.first / static_cast<double>(it->second.second)));
    }
    rows.push_back(row);
  }
  s["table10"] = {{"columns", columns}, {"rows", rows}};
  s["fig50"] = stageTimeBoxes(in.json);
  if (s["fig50"].empty())
    s["notes"].push_back("Fig 50 needs the trials' wall.stage_total_ms: these were run with --no-wall-times");
  s["commands"].push_back("probgrasp table '" + in.source + "' --kind sim");
}

void addFuseSection(const DetectedInput& in, ReportBuilder& b) {
  auto& s = b.addSection("facts", in.source, "Fusion run summary");
  nlohmann::json facts = nlohmann::json::object();
  for (auto it = in.json.begin(); it != in.json.end(); ++it)
    if (!it.value().is_structured()) facts[it.key()] = it.value();
  s["facts"] = facts;
  if (in.json.contains("timing")) s["timing"] = in.json["timing"];
}

}  // namespace probgrasp::report
