// Results file I/O and shard merging (CLI.md "eval JSON keys").
#include "probgrasp/eval/results.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <tuple>

#include "probgrasp/core/error.hpp"

namespace probgrasp::eval {
namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double getNumber(const nlohmann::json& j, const char* key, const std::string& src, const std::string& where) {
  if (!j.contains(key)) throwDataError(src, where + key, "missing");
  const auto& v = j.at(key);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throwDataError(src, where + key, "not a number");
  return v.get<double>();
}
size_t getCount(const nlohmann::json& j, const char* key, const std::string& src, const std::string& where) {
  if (!j.contains(key)) throwDataError(src, where + key, "missing");
  const auto& v = j.at(key);
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
    throwDataError(src, where + key, "not a non-negative integer");
  return v.get<size_t>();
}
std::string getString(const nlohmann::json& j, const char* key, const std::string& src, const std::string& where,
                      bool required = true) {
  if (!j.contains(key)) {
    if (required) throwDataError(src, where + key, "missing");
    return "";
  }
  if (!j.at(key).is_string()) throwDataError(src, where + key, "not a string");
  return j.at(key).get<std::string>();
}
}  // namespace

nlohmann::json toJson(const SceneVariantResult& r) {
  const auto& rc = r.reconstruction;
  const auto& u = r.uncertainty;
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : r.error_vs_sigma) bins.push_back(toJson(b));
  nlohmann::json tt = nlohmann::json::array();
  for (const auto& p : r.tanks_and_temples) tt.push_back(toJson(p));
  nlohmann::json j = {
      {"scene", r.scene},
      {"spec", r.spec},
      {"gt_spec", r.gt_spec},
      {"category", r.category},
      {"bin", r.bin},
      {"variant", r.variant},
      {"point_distance_mm", num(rc.point_distance_m * 1e3)},
      {"outliers_pct", num(rc.outlier_fraction * 100)},
      {"completeness_pct", num(rc.completeness * 100)},
      {"fscore_pct", num(rc.fscore * 100)},
      {"me_mm", num(u.me_m * 1e3)},
      {"we_mm", num(u.we_m * 1e3)},
      {"we_over_me", num(u.we_over_me)},
      {"n_points", rc.counts.n_points},
      {"n_gt_points", rc.counts.n_gt_points},
      {"n_points_unthresholded", r.n_points_unthresholded},
      {"error_vs_sigma", bins},
      {"tanks_and_temples", {{"voxel_mm", r.tt_voxel_m * 1e3}, {"scores", tt}}},
      {"counts",
       {{"n_inliers", rc.counts.n_inliers},
        {"n_outliers", rc.counts.n_outliers},
        {"n_gt_inliers", rc.counts.n_gt_inliers},
        {"inlier_distance_sum_mm", rc.counts.inlier_distance_sum_m * 1e3},
        {"me_n", u.counts.n},
        {"error_sum_mm", u.counts.error_sum_m * 1e3},
        {"weighted_error_sum_mm", u.counts.weighted_error_sum_m * 1e3},
        {"weight_sum", u.counts.weight_sum}}},
  };
  if (!r.fusion_parameters.is_null()) j["fusion_parameters"] = r.fusion_parameters;
  if (!r.timing.is_null()) j["timing"] = r.timing;
  return j;
}

SceneVariantResult resultFromJson(const nlohmann::json& j, const std::string& src) {
  if (!j.is_object()) throwDataError(src, "results[]", "not an object");
  SceneVariantResult r;
  r.scene = getString(j, "scene", src, "");
  const std::string where = "results[" + r.scene + "].";
  r.variant = getString(j, "variant", src, where);
  const std::string w = "results[" + r.scene + "/" + r.variant + "].";
  r.category = getString(j, "category", src, w);
  r.bin = getString(j, "bin", src, w, false);
  r.spec = getString(j, "spec", src, w, false);
  r.gt_spec = getString(j, "gt_spec", src, w, false);
  if (!j.contains("counts") || !j.at("counts").is_object()) throwDataError(src, w + "counts", "missing");
  const auto& c = j.at("counts");
  const std::string wc = w + "counts.";
  ReconstructionCounts rc;
  rc.n_points = getCount(j, "n_points", src, w);
  rc.n_gt_points = getCount(j, "n_gt_points", src, w);
  rc.n_inliers = getCount(c, "n_inliers", src, wc);
  rc.n_outliers = getCount(c, "n_outliers", src, wc);
  rc.n_gt_inliers = getCount(c, "n_gt_inliers", src, wc);
  rc.inlier_distance_sum_m = getNumber(c, "inlier_distance_sum_mm", src, wc) * 1e-3;
  if (rc.n_inliers + rc.n_outliers != rc.n_points)
    throwDataError(src, wc + "n_inliers", "n_inliers + n_outliers != n_points");
  if (rc.n_gt_inliers > rc.n_gt_points) throwDataError(src, wc + "n_gt_inliers", "larger than n_gt_points");
  r.reconstruction = reconstructionFromCounts(rc);
  UncertaintyCounts uc;
  uc.n = getCount(c, "me_n", src, wc);
  uc.error_sum_m = getNumber(c, "error_sum_mm", src, wc) * 1e-3;
  uc.weighted_error_sum_m = getNumber(c, "weighted_error_sum_mm", src, wc) * 1e-3;
  uc.weight_sum = getNumber(c, "weight_sum", src, wc);
  r.uncertainty = uncertaintyFromCounts(uc);
  if (j.contains("n_points_unthresholded")) r.n_points_unthresholded = getCount(j, "n_points_unthresholded", src, w);
  if (j.contains("error_vs_sigma")) {
    const auto& bins = j.at("error_vs_sigma");
    if (!bins.is_array()) throwDataError(src, w + "error_vs_sigma", "not an array");
    for (size_t i = 0; i < bins.size(); ++i) {
      const std::string wb = w + "error_vs_sigma[" + std::to_string(i) + "].";
      ErrorSigmaBin b;
      b.inv_sigma_lo = getNumber(bins[i], "inv_sigma_lo", src, wb);
      b.inv_sigma_hi = getNumber(bins[i], "inv_sigma_hi", src, wb);
      b.count = bins[i].contains("count") ? getCount(bins[i], "count", src, wb) : 0;
      b.median_m = getNumber(bins[i], "median_mm", src, wb) * 1e-3;
      b.q375_m = getNumber(bins[i], "q375_mm", src, wb) * 1e-3;
      b.q625_m = getNumber(bins[i], "q625_mm", src, wb) * 1e-3;
      b.q25_m = getNumber(bins[i], "q25_mm", src, wb) * 1e-3;
      b.q75_m = getNumber(bins[i], "q75_mm", src, wb) * 1e-3;
      r.error_vs_sigma.push_back(b);
    }
  }
  if (j.contains("tanks_and_temples")) {
    const auto& tt = j.at("tanks_and_temples");
    const std::string wt = w + "tanks_and_temples.";
    r.tt_voxel_m = getNumber(tt, "voxel_mm", src, wt) * 1e-3;
    if (tt.contains("scores") && tt.at("scores").is_array()) {
      for (const auto& s : tt.at("scores")) {
        PrecisionRecall p;
        p.threshold_m = getNumber(s, "threshold_mm", src, wt) * 1e-3;
        p.precision = getNumber(s, "precision_pct", src, wt) / 100;
        p.recall = getNumber(s, "recall_pct", src, wt) / 100;
        p.fscore = getNumber(s, "fscore_pct", src, wt) / 100;
        r.tanks_and_temples.push_back(p);
      }
    }
  }
  if (j.contains("fusion_parameters")) r.fusion_parameters = j.at("fusion_parameters");
  if (j.contains("timing")) r.timing = j.at("timing");
  return r;
}

std::vector<SceneVariantResult> loadResults(const std::filesystem::path& file) {
  const std::string src = file.string();
  std::ifstream in(file);
  if (!in) throwDataError(src, "", "cannot open results file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throwDataError(src, "", std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("results") || !j.at("results").is_array())
    throwDataError(src, "results", "missing: not a `probgrasp eval` results file");
  std::vector<SceneVariantResult> out;
  for (const auto& e : j.at("results")) out.push_back(resultFromJson(e, src));
  return out;
}

int variantRank(const std::string& v) {
  static const std::array<const char*, 8> order = {"proposed",    "sensor-model", "bylow-exp", "bylow-lin",
                                                   "bylow-const", "traditional",  "open3d",    "open3d-scalable"};
  for (size_t i = 0; i < order.size(); ++i)
    if (v == order[i]) return static_cast<int>(i);
  return static_cast<int>(order.size());
}

int categoryRank(const std::string& c) {
  static const std::array<const char*, 6> order = {"large_size", "complex_shape", "high_gloss",
                                                   "matte",      "glossy",        "chrome"};
  for (size_t i = 0; i < order.size(); ++i)
    if (c == order[i]) return static_cast<int>(i);
  return static_cast<int>(order.size());
}

int binRank(const std::string& b) {
  if (b == "full") return 0;
  if (b == "low") return 1;
  return 2;
}

std::vector<SceneVariantResult> mergeResults(const std::vector<std::vector<SceneVariantResult>>& parts,
                                             const std::vector<std::string>& sources) {
  std::map<std::pair<std::string, std::string>, std::pair<SceneVariantResult, std::string>> seen;
  for (size_t p = 0; p < parts.size(); ++p) {
    const std::string src = p < sources.size() ? sources[p] : "input " + std::to_string(p + 1);
    for (const auto& r : parts[p]) {
      const auto key = std::make_pair(r.scene, r.variant);
      auto it = seen.find(key);
      if (it == seen.end()) {
        seen.emplace(key, std::make_pair(r, src));
        continue;
      }
      nlohmann::json a = toJson(it->second.first), b = toJson(r);
      a.erase("timing");
      b.erase("timing");
      if (a != b)
        throwDataError(src, "results[" + r.scene + "/" + r.variant + "]",
                       "conflicts with the same scene and variant in " + it->second.second);
    }
  }
  std::vector<SceneVariantResult> out;
  for (auto& [k, v] : seen) out.push_back(v.first);
  std::stable_sort(out.begin(), out.end(), [](const SceneVariantResult& a, const SceneVariantResult& b) {
    return std::make_tuple(a.scene, variantRank(a.variant), a.variant) <
           std::make_tuple(b.scene, variantRank(b.variant), b.variant);
  });
  return out;
}

}  // namespace probgrasp::eval
