// The pooled held-out counts (holdout_table.hpp): median from the 1 um histogram against a
// brute-force median, pooling, JSON round trip and the tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/holdout_table.hpp"

using namespace probgrasp;
using namespace probgrasp::eval;

namespace {
double bruteMedianUm(std::vector<double> e_m) {
  for (double& e : e_m) e = std::min(std::round(e * 1e6), double(kHoldoutHistogramCapUm));
  std::sort(e_m.begin(), e_m.end());
  const size_t n = e_m.size();
  return 0.5 * (e_m[(n - 1) / 2] + e_m[n / 2]);
}
nlohmann::json file(const std::string& scene, const std::string& variant, const HoldoutCounts& c) {
  nlohmann::json r = toJson(c);
  r["scene"] = scene;
  r["variant"] = variant;
  r["sigma_calibration"] = nlohmann::json::array({{{"inv_sigma_lo", 500.0},
                                                   {"inv_sigma_hi", 1000.0},
                                                   {"count", 3},
                                                   {"median_mm", 1.5},
                                                   {"q375_mm", 1.4},
                                                   {"q625_mm", 1.6},
                                                   {"q25_mm", 1.0},
                                                   {"q75_mm", 2.0}}});
  return {{"kind", kHoldoutResultsKind}, {"results", nlohmann::json::array({r})}};
}
}  // namespace

TEST(HoldoutTable, MedianFromHistogramEqualsBruteForce) {
  std::mt19937 rng(7);
  std::exponential_distribution<double> dist(500.0);  // mean 2 mm
  for (size_t n : {1u, 2u, 3u, 10u, 1001u, 5000u}) {
    std::vector<double> e;
    HoldoutCounts c;
    for (size_t i = 0; i < n; ++i) {
      e.push_back(dist(rng));
      c.add(e.back());
    }
    EXPECT_NEAR(c.medianAbsError() * 1e6, bruteMedianUm(e), 1e-6) << n;
    double sum = 0;
    for (double x : e) sum += x;
    EXPECT_NEAR(c.meanAbsError(), sum / double(n), 1e-12);
  }
  HoldoutCounts big;
  for (int i = 0; i < 3; ++i) big.add(0.5);  // beyond the 100 mm cap: the last bin
  EXPECT_NEAR(big.medianAbsError(), 0.1, 1e-12);
  EXPECT_NEAR(big.meanAbsError(), 0.5, 1e-12);  // the exact sum
  EXPECT_TRUE(std::isnan(HoldoutCounts{}.medianAbsError()));
  EXPECT_TRUE(std::isnan(HoldoutCounts{}.coverage()));
}

TEST(HoldoutTable, PoolsAndRoundTrips) {
  HoldoutCounts a, b;
  a.measured = 10;
  for (double e : {0.001, 0.002, 0.003}) a.add(e);
  b.measured = 4;
  for (double e : {0.010, 0.020}) b.add(e);
  HoldoutCounts pooled = a;
  pooled += b;
  EXPECT_EQ(pooled.measured, 14u);
  EXPECT_EQ(pooled.predicted, 5u);
  EXPECT_NEAR(pooled.coverage(), 5.0 / 14, 1e-12);
  EXPECT_NEAR(pooled.medianAbsError(), 0.003, 1e-12);
  EXPECT_NEAR(pooled.meanAbsError(), 0.036 / 5, 1e-12);
  const HoldoutCounts back = holdoutCountsFromJson(toJson(pooled), "x.json", "r.");
  EXPECT_EQ(back.histogram, pooled.histogram);
  EXPECT_EQ(back.measured, 14u);
  nlohmann::json bad = toJson(pooled);
  bad["n_predicted_pixels"] = 6;
  try {
    holdoutCountsFromJson(bad, "x.json", "r.");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("abs_error_histogram_um"), std::string::npos);
  }

  const std::string md =
      renderHoldoutTable({file("s1", "traditional", a), file("s2", "traditional", b), file("s1", "proposed", b)},
                         {"a.json", "b.json", "c.json"}, TableFormat::Markdown);
  // Columns: proposed before traditional; s1 row: proposed = b's numbers, traditional = a's.
  EXPECT_NE(md.find("| Scene | median |e| (mm): proposed | median |e| (mm): traditional |"), std::string::npos) << md;
  EXPECT_NE(md.find("| s1 | 15.000 | 2.000 | 15.000 | 2.000 | 50.0 | 30.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| s2 | n/a | 15.000 | n/a | 15.000 | n/a | 50.0 |"), std::string::npos) << md;
  // Total traditional = a + b pooled: median 3 mm, mean 7.2 mm, 5/14 = 35.7 %.
  EXPECT_NE(md.find("| Total | 15.000 | 3.000 | 15.000 | 7.200 | 50.0 | 35.7 |"), std::string::npos) << md;
  const std::string csv = renderHoldoutTable({file("s1", "proposed", a)}, {"a.json"}, TableFormat::Csv);
  EXPECT_NE(csv.find("s1,2.000,2.000,30.0"), std::string::npos) << csv;
  const std::string tex = renderHoldoutTable({file("s1", "proposed", a)}, {"a.json"}, TableFormat::Latex);
  EXPECT_NE(tex.find("\\begin{tabular}"), std::string::npos);
  // A repeated pair with other numbers is refused.
  EXPECT_THROW(renderHoldoutTable({file("s1", "proposed", a), file("s1", "proposed", b)}, {"a.json", "b.json"},
                                  TableFormat::Markdown),
               DataError);
  const std::string cal = renderHoldoutCalibrationTable({file("s1", "proposed", a)}, {"a.json"}, TableFormat::Csv);
  // sigma from 1/1000 m = 1 mm to 1/500 m = 2 mm.
  EXPECT_NE(cal.find("s1,proposed,1,1.000,2.000,3,1.500,1.000,2.000"), std::string::npos) << cal;
}
