#include "probgrasp/eval/sim_table.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::eval {

Interval wilsonInterval(size_t k, size_t n, double z) {
  if (n == 0) return {};
  const double N = static_cast<double>(n), p = static_cast<double>(k) / N, z2 = z * z;
  const double centre = (p + z2 / (2 * N)) / (1 + z2 / N);
  const double half = z / (1 + z2 / N) * std::sqrt(p * (1 - p) / N + z2 / (4 * N * N));
  return {p, std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Interval meanInterval(const std::vector<double>& v, double z) {
  if (v.empty()) return {};
  double sum = 0;
  for (double x : v) sum += x;
  const double mean = sum / static_cast<double>(v.size());
  if (v.size() < 2) return {mean, mean, mean};
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double half = z * std::sqrt(ss / static_cast<double>(v.size() - 1)) / std::sqrt(static_cast<double>(v.size()));
  return {mean, mean - half, mean + half};
}

std::vector<nlohmann::json> readJsonLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwDataError(path, "", "cannot open the file");
  std::vector<nlohmann::json> out;
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception& e) {
      throwDataError(path, "line " + std::to_string(n), std::string("not JSON: ") + e.what());
    }
  }
  return out;
}

namespace {

struct Row {
  std::string setup, policy;
  size_t trials = 0, success = 0, failure = 0, abort = 0, no_path = 0, executed = 0, agree = 0;
  std::vector<double> st, d;
};

std::string field(const nlohmann::json& t, const char* key, size_t i) {
  if (!t.contains(key) || !t[key].is_string())
    throwDataError("trial " + std::to_string(i), key, "missing or not a string");
  return t[key].get<std::string>();
}

std::string pct(const Interval& i) {
  return fmt::format("{:.0f} % [{:.0f}, {:.0f}]", 100 * i.value, 100 * i.lo, 100 * i.hi);
}
std::string num(const Interval& i, size_t n, int digits) {
  if (n == 0) return "n/a";
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", i.value, digits, i.lo, digits, i.hi, digits);
}

}  // namespace

std::string renderSimTable(const std::vector<nlohmann::json>& trials, TableFormat format) {
  if (trials.empty()) throwDataError("trials", "", "no trial lines");
  std::vector<Row> rows;
  std::map<std::pair<std::string, std::string>, size_t> index;
  for (size_t i = 0; i < trials.size(); ++i) {
    const auto& t = trials[i];
    const std::string setup = field(t, "setup", i), policy = field(t, "policy", i), outcome = field(t, "outcome", i);
    auto [it, fresh] = index.emplace(std::make_pair(setup, policy), rows.size());
    if (fresh) {
      rows.emplace_back();
      rows.back().setup = setup;
      rows.back().policy = policy;
    }
    Row& r = rows[it->second];
    ++r.trials;
    if (outcome == "success")
      ++r.success;
    else if (outcome == "failure")
      ++r.failure;
    else if (outcome == "abort")
      ++r.abort;
    else if (outcome == "no-path")
      ++r.no_path;
    else
      throwDataError("trial " + std::to_string(i), "outcome", "unknown outcome '" + outcome + "'");
    if (outcome == "success" || outcome == "failure") {
      r.st.push_back(t.at("st_sim_s").get<double>());
      r.d.push_back(t.at("distance_m").get<double>());
      ++r.executed;
      if (t.value("analytic_agrees", false)) ++r.agree;
    }
  }
  const std::vector<std::string> head = {"Setup", "Policy", "Trials", "SR",      "FR",
                                         "AR",    "ST (s)", "D (m)",  "no-path", "Analytic agrees"};
  std::vector<std::vector<std::string>> cells;
  for (const Row& r : rows) {
    const size_t n = r.trials - r.no_path;
    cells.push_back({r.setup, r.policy, std::to_string(r.trials), pct(wilsonInterval(r.success, n)),
                     pct(wilsonInterval(r.failure, n)), pct(wilsonInterval(r.abort, n)),
                     num(meanInterval(r.st), r.st.size(), 1), num(meanInterval(r.d), r.d.size(), 2),
                     std::to_string(r.no_path),
                     r.executed ? fmt::format("{}/{}", r.agree, r.executed) : std::string("n/a")});
  }
  std::ostringstream os;
  auto join = [&](const std::vector<std::string>& v, const std::string& sep) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
    return s;
  };
  if (format == TableFormat::Csv) {
    auto q = [](std::string s) { return "\"" + s + "\""; };
    std::vector<std::string> h;
    for (const auto& x : head) h.push_back(q(x));
    os << join(h, ",") << "\n";
    for (const auto& row : cells) {
      std::vector<std::string> c;
      for (const auto& x : row) c.push_back(q(x));
      os << join(c, ",") << "\n";
    }
  } else if (format == TableFormat::Latex) {
    os << "\\begin{tabular}{" << std::string(head.size(), 'l') << "}\n\\hline\n"
       << join(head, " & ") << " \\\\\n\\hline\n";
    for (auto row : cells) {
      for (auto& c : row) {
        std::string e;
        for (char ch : c) e += ch == '%' ? std::string("\\%") : std::string(1, ch);
        c = e;
      }
      os << join(row, " & ") << " \\\\\n";
    }
    os << "\\hline\n\\end{tabular}\n";
  } else {
    os << "| " << join(head, " | ") << " |\n|" << std::string();
    for (size_t i = 0; i < head.size(); ++i) os << "---|";
    os << "\n";
    for (const auto& row : cells) os << "| " << join(row, " | ") << " |\n";
  }
  return os.str();
}

}  // namespace probgrasp::eval
