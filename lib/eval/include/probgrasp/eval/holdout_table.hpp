#pragma once
// The numbers of the held-out depth evaluation (`probgrasp eval --holdout K`, holdout.hpp)
// that can be pooled exactly over scenes, their JSON form, and the tables printed from a
// holdout results file (`eval --holdout`, `probgrasp table --kind holdout|holdout-calibration`).
//
// Per held-out pixel: measured depth z_m (valid: finite, inside the fusion's depth range)
// and the ray-cast prediction z_p of the volume fused without that frame (0 = no hit).
//  * coverage = #(valid z_m with a hit) / #(valid z_m);
//  * |e| = |z_p - z_m| over the pixels with both; mean |e| = sum |e| / n (exact sum kept);
//  * median |e| from a histogram of |e| rounded to 1 um (errors of 100 mm and more share
//    the last bin, so the median is exact to 1 um while fewer than half are that large):
//    the mean of the order statistics floor((n-1)/2) and ceil((n-1)/2).
// Results file: {"kind": "probgrasp-eval-holdout-results", "results": [...], "scenes":
// [...], "parameters", "shard"} with the layout of the eval results file (shard_merge.hpp
// merges both kinds).
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/eval/table.hpp"

namespace probgrasp::eval {

inline constexpr const char* kHoldoutResultsKind = "probgrasp-eval-holdout-results";
inline constexpr int64_t kHoldoutHistogramCapUm = 100000;  ///< 100 mm: the last bin holds all larger errors

struct HoldoutCounts {
  size_t measured = 0;                    ///< valid measured pixels of the held-out frames
  size_t predicted = 0;                   ///< of those, pixels with a ray-cast hit
  double abs_error_sum_m = 0;             ///< sum of |z_p - z_m| over the predicted pixels
  std::map<int64_t, uint64_t> histogram;  ///< |e| rounded to um (capped) -> count

  void add(double abs_error_m);  ///< one predicted pixel
  HoldoutCounts& operator+=(const HoldoutCounts& o);
  double coverage() const;        ///< NaN when measured = 0
  double meanAbsError() const;    ///< [m]; NaN when predicted = 0
  double medianAbsError() const;  ///< [m] from the histogram; NaN when predicted = 0
};

/// Keys of one result: n_measured_pixels, n_predicted_pixels, coverage_pct,
/// mean_abs_error_mm, median_abs_error_mm, abs_error_sum_mm, abs_error_histogram_um
/// ([[um, count], ...] ascending).
nlohmann::json toJson(const HoldoutCounts& c);
/// Reads those keys from one result object; DataError naming `source` and the field.
HoldoutCounts holdoutCountsFromJson(const nlohmann::json& result, const std::string& source, const std::string& where);

/// Whether `j` is a holdout results file.
bool isHoldoutResults(const nlohmann::json& j);
/// Reads a holdout results file; DataError naming the file for a missing file, bad JSON
/// or another kind.
nlohmann::json loadHoldoutResults(const std::string& path);

/// The held-out table: one row per scene (sorted by name) and a pooled Total row; per
/// variant (CLI.md order) the columns median |e| (mm, 3 decimals), mean |e| (mm, 3
/// decimals), coverage (%, 1 decimal). `files` are holdout results files (shards
/// concatenated; a scene/variant pair repeated with other numbers is a DataError).
std::string renderHoldoutTable(const std::vector<nlohmann::json>& files, const std::vector<std::string>& sources,
                               TableFormat format);
/// The sigma-calibration curve per scene and variant: per bin of 1/sigma the sigma range
/// [mm], the pixel count and the median, q25 and q75 of |e| [mm].
std::string renderHoldoutCalibrationTable(const std::vector<nlohmann::json>& files,
                                          const std::vector<std::string>& sources, TableFormat format);

}  // namespace probgrasp::eval
