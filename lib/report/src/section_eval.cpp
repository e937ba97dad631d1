// `probgrasp eval` results: Tables 4 and 5 exactly as `probgrasp table` renders them (one
// body for the pooling, lib/eval), the per scene x variant numbers as stored in the JSON,
// and the Fig 28 bins.
#include <sstream>

#include "builder.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/results.hpp"
#include "probgrasp/eval/table.hpp"

namespace probgrasp::report {
namespace {

/// One CSV line of eval::renderTable (fields quoted when they hold , or ").
std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

nlohmann::json tableJson(const std::vector<eval::SceneVariantResult>& rs, eval::TableKind kind) {
  eval::TableOptions o;
  o.kind = kind;
  o.format = eval::TableFormat::Csv;
  std::istringstream in(eval::renderTable(rs, o));
  std::string line;
  nlohmann::json t = {{"columns", nlohmann::json::array()}, {"rows", nlohmann::json::array()}};
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (header) {
      t["columns"] = csvFields(line);
      header = false;
    } else {
      t["rows"].push_back(csvFields(line));
    }
  }
  return t;
}

}  // namespace

void addEvalSection(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  std::vector<eval::SceneVariantResult> rs;
  for (const auto& e : j.at("results")) rs.push_back(eval::resultFromJson(e, in.source));
  if (rs.empty()) throwDataError(in.source, "results", "empty: nothing to report");
  auto& s = b.addSection("eval", in.source, "Reconstruction evaluation (thesis 3.3.1)");
  s["table4"] = tableJson(rs, eval::TableKind::Reconstruction);
  s["table5"] = tableJson(rs, eval::TableKind::Uncertainty);
  static const char* kKeys[] = {"scene",        "variant",          "category",   "bin",   "point_distance_mm",
                                "outliers_pct", "completeness_pct", "fscore_pct", "me_mm", "we_mm",
                                "we_over_me",   "n_points",         "n_gt_points"};
  nlohmann::json rows = nlohmann::json::array(), fig28 = nlohmann::json::array();
  for (const auto& r : j.at("results")) {
    nlohmann::json row = nlohmann::json::array();
    for (const char* k : kKeys) row.push_back(r.contains(k) ? r.at(k) : nlohmann::json(nullptr));
    rows.push_back(row);
    if (r.contains("error_vs_sigma"))
      fig28.push_back({{"scene", r.at("scene")}, {"variant", r.at("variant")}, {"bins", r.at("error_vs_sigma")}});
  }
  s["results"] = {{"columns", kKeys}, {"rows", rows}};
  s["fig28"] = fig28;
  if (fig28.empty()) s["notes"].push_back("no error_vs_sigma bins in the results: Fig 28 is not drawn");
  s["commands"].push_back("probgrasp table '" + in.source + "' --kind reconstruction --format md");
  s["commands"].push_back("probgrasp table '" + in.source + "' --kind uncertainty --format md");
  s["commands"].push_back("/usr/bin/python3 eval/plots/fig28_error_vs_sigma.py '" + in.source + "' --out fig28.png");
  if (j.contains("parameters")) s["parameters"] = j["parameters"];
}

}  // namespace probgrasp::report
