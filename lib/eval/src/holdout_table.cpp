// Pooled held-out counts, their JSON form and the held-out tables (holdout_table.hpp).
#include "probgrasp/eval/holdout_table.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/results.hpp"

namespace probgrasp::eval {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  return fmt::format("{:.{}f}", v, decimals);
}

const nlohmann::json& field(const nlohmann::json& j, const char* key, const std::string& src, const std::string& w) {
  if (!j.is_object() || !j.contains(key)) throwDataError(src, w + key, "missing");
  return j.at(key);
}
size_t countField(const nlohmann::json& j, const char* key, const std::string& src, const std::string& w) {
  const auto& v = field(j, key, src, w);
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
    throwDataError(src, w + key, "not a non-negative integer");
  return v.get<size_t>();
}
double numberField(const nlohmann::json& j, const char* key, const std::string& src, const std::string& w) {
  const auto& v = field(j, key, src, w);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) throwDataError(src, w + key, "not a number");
  return v.get<double>();
}
std::string stringField(const nlohmann::json& j, const char* key, const std::string& src, const std::string& w) {
  const auto& v = field(j, key, src, w);
  if (!v.is_string()) throwDataError(src, w + key, "not a string");
  return v.get<std::string>();
}

/// (scene, variant) -> result object, over all files; repeated pairs must be identical.
struct Entry {
  const nlohmann::json* result;
  std::string source;
};
using Key = std::tuple<std::string, int, std::string>;  // scene, variant rank, variant

std::map<Key, Entry> collect(const std::vector<nlohmann::json>& files, const std::vector<std::string>& sources) {
  std::map<Key, Entry> out;
  for (size_t f = 0; f < files.size(); ++f) {
    const std::string& src = sources.at(f);
    if (!isHoldoutResults(files[f])) throwDataError(src, "kind", std::string("not a ") + kHoldoutResultsKind + " file");
    const auto& results = field(files[f], "results", src, "");
    if (!results.is_array()) throwDataError(src, "results", "not an array");
    for (size_t i = 0; i < results.size(); ++i) {
      const std::string w = "results[" + std::to_string(i) + "].";
      const std::string scene = stringField(results[i], "scene", src, w);
      const std::string variant = stringField(results[i], "variant", src, w);
      const Key key{scene, variantRank(variant), variant};
      auto it = out.find(key);
      if (it == out.end()) {
        out.emplace(key, Entry{&results[i], src});
        continue;
      }
      nlohmann::json a = *it->second.result, b = results[i];
      a.erase("timing");
      b.erase("timing");
      if (a != b) throwDataError(src, w + "scene", scene + "/" + variant + " differs from " + it->second.source);
    }
  }
  if (out.empty()) throwDataError(sources.empty() ? "" : sources[0], "results", "no results to tabulate");
  return out;
}
}  // namespace

void HoldoutCounts::add(double abs_error_m) {
  ++predicted;
  abs_error_sum_m += abs_error_m;
  const double um = std::round(abs_error_m * 1e6);
  const int64_t bin = um >= double(kHoldoutHistogramCapUm) ? kHoldoutHistogramCapUm : static_cast<int64_t>(um);
  ++histogram[bin];
}

HoldoutCounts& HoldoutCounts::operator+=(const HoldoutCounts& o) {
  measured += o.measured;
  predicted += o.predicted;
  abs_error_sum_m += o.abs_error_sum_m;
  for (const auto& [um, n] : o.histogram) histogram[um] += n;
  return *this;
}

double HoldoutCounts::coverage() const { return measured ? double(predicted) / double(measured) : kNaN; }
double HoldoutCounts::meanAbsError() const { return predicted ? abs_error_sum_m / double(predicted) : kNaN; }

double HoldoutCounts::medianAbsError() const {
  uint64_t n = 0;
  for (const auto& [um, c] : histogram) n += c;
  if (n == 0) return kNaN;
  const uint64_t lo = (n - 1) / 2, hi = n / 2;  // ranks of the two middle order statistics
  double v_lo = kNaN, v_hi = kNaN;
  uint64_t seen = 0;
  for (const auto& [um, c] : histogram) {
    if (std::isnan(v_lo) && lo < seen + c) v_lo = double(um);
    if (hi < seen + c) {
      v_hi = double(um);
      break;
    }
    seen += c;
  }
  return 0.5 * (v_lo + v_hi) * 1e-6;
}

nlohmann::json toJson(const HoldoutCounts& c) {
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& [um, n] : c.histogram) hist.push_back({um, n});
  return {{"n_measured_pixels", c.measured},
          {"n_predicted_pixels", c.predicted},
          {"coverage_pct", num(c.coverage() * 100)},
          {"mean_abs_error_mm", num(c.meanAbsError() * 1e3)},
          {"median_abs_error_mm", num(c.medianAbsError() * 1e3)},
          {"abs_error_sum_mm", c.abs_error_sum_m * 1e3},
          {"abs_error_histogram_um", hist}};
}

HoldoutCounts holdoutCountsFromJson(const nlohmann::json& r, const std::string& src, const std::string& w) {
  HoldoutCounts c;
  c.measured = countField(r, "n_measured_pixels", src, w);
  c.predicted = countField(r, "n_predicted_pixels", src, w);
  c.abs_error_sum_m = numberField(r, "abs_error_sum_mm", src, w) * 1e-3;
  const auto& hist = field(r, "abs_error_histogram_um", src, w);
  if (!hist.is_array()) throwDataError(src, w + "abs_error_histogram_um", "not an array");
  uint64_t total = 0;
  for (size_t i = 0; i < hist.size(); ++i) {
    const auto& e = hist[i];
    if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() || !e[1].is_number_integer() ||
        e[0].get<long long>() < 0 || e[1].get<long long>() < 1)
      throwDataError(src, w + "abs_error_histogram_um[" + std::to_string(i) + "]", "not a pair [um >= 0, count >= 1]");
    c.histogram[e[0].get<int64_t>()] += e[1].get<uint64_t>();
    total += e[1].get<uint64_t>();
  }
  if (total != c.predicted)
    throwDataError(src, w + "abs_error_histogram_um", "counts do not sum to n_predicted_pixels");
  if (c.predicted > c.measured) throwDataError(src, w + "n_predicted_pixels", "exceeds n_measured_pixels");
  return c;
}

bool isHoldoutResults(const nlohmann::json& j) { return j.is_object() && j.value("kind", "") == kHoldoutResultsKind; }

nlohmann::json loadHoldoutResults(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwDataError(path, "", "cannot open results file");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throwDataError(path, "", "invalid JSON");
  if (!isHoldoutResults(j))
    throwDataError(path, "kind", std::string("not a ") + kHoldoutResultsKind + " file (written by eval --holdout K)");
  return j;
}

std::string renderHoldoutTable(const std::vector<nlohmann::json>& files, const std::vector<std::string>& sources,
                               TableFormat format) {
  const auto entries = collect(files, sources);
  std::set<std::tuple<int, std::string>> variant_set;
  std::set<std::string> scene_set;
  for (const auto& [k, e] : entries) {
    variant_set.emplace(std::get<1>(k), std::get<2>(k));
    scene_set.insert(std::get<0>(k));
  }
  std::vector<std::string> variants;
  for (const auto& v : variant_set) variants.push_back(std::get<1>(v));
  std::vector<std::string> columns = {"Scene"};
  for (const char* group : {"median |e| (mm)", "mean |e| (mm)", "coverage (%)"})
    for (const auto& v : variants) columns.push_back(std::string(group) + ": " + v);
  std::map<std::string, HoldoutCounts> total;
  std::vector<std::vector<std::string>> rows;
  const auto row = [&](const std::string& label, const std::map<std::string, HoldoutCounts>& per_variant) {
    std::vector<std::string> r = {label};
    std::vector<const HoldoutCounts*> cs;
    static const HoldoutCounts none;
    for (const auto& v : variants) {
      auto it = per_variant.find(v);
      cs.push_back(it == per_variant.end() ? &none : &it->second);
    }
    for (const auto* c : cs) r.push_back(fixed(c->medianAbsError() * 1e3, 3));
    for (const auto* c : cs) r.push_back(fixed(c->meanAbsError() * 1e3, 3));
    for (const auto* c : cs) r.push_back(fixed(c->coverage() * 100, 1));
    rows.push_back(r);
  };
  for (const auto& scene : scene_set) {
    std::map<std::string, HoldoutCounts> per_variant;
    for (const auto& [k, e] : entries)
      if (std::get<0>(k) == scene) {
        const HoldoutCounts c = holdoutCountsFromJson(*e.result, e.source, "results[" + scene + "].");
        per_variant[std::get<2>(k)] = c;
        total[std::get<2>(k)] += c;
      }
    row(scene, per_variant);
  }
  row("Total", total);
  return renderPlainTable(columns, rows, 1, format);
}

std::string renderHoldoutCalibrationTable(const std::vector<nlohmann::json>& files,
                                          const std::vector<std::string>& sources, TableFormat format) {
  const auto entries = collect(files, sources);
  const std::vector<std::string> columns = {"Scene",           "Variant",       "Bin",
                                            "sigma from (mm)", "sigma to (mm)", "pixels",
                                            "median |e| (mm)", "q25 |e| (mm)",  "q75 |e| (mm)"};
  std::vector<std::vector<std::string>> rows;
  for (const auto& [k, e] : entries) {
    const std::string w = "results[" + std::get<0>(k) + "/" + std::get<2>(k) + "].";
    const auto& bins = field(*e.result, "sigma_calibration", e.source, w);
    if (!bins.is_array()) throwDataError(e.source, w + "sigma_calibration", "not an array");
    for (size_t b = 0; b < bins.size(); ++b) {
      const std::string wb = w + "sigma_calibration[" + std::to_string(b) + "].";
      // Bins are over 1/sigma [1/m]: sigma runs from 1/hi to 1/lo.
      const double lo = numberField(bins[b], "inv_sigma_lo", e.source, wb);
      const double hi = numberField(bins[b], "inv_sigma_hi", e.source, wb);
      rows.push_back({std::get<0>(k), std::get<2>(k), std::to_string(b + 1), fixed(1e3 / hi, 3),
                      lo > 0 ? fixed(1e3 / lo, 3) : "inf", std::to_string(countField(bins[b], "count", e.source, wb)),
                      fixed(numberField(bins[b], "median_mm", e.source, wb), 3),
                      fixed(numberField(bins[b], "q25_mm", e.source, wb), 3),
                      fixed(numberField(bins[b], "q75_mm", e.source, wb), 3)});
    }
  }
  return renderPlainTable(columns, rows, 3, format);
}

}  // namespace probgrasp::eval
