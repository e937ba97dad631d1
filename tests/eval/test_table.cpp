// Tables 4 and 5: Total-row aggregation with hand-computed numbers, golden files for
// every format, input-order independence, shard merging.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/results.hpp"
#include "probgrasp/eval/table.hpp"

using namespace probgrasp;
using namespace probgrasp::eval;
namespace fs = std::filesystem;

namespace {
SceneVariantResult make(const std::string& scene, const std::string& bin, const std::string& cat,
                        const std::string& variant, size_t n, size_t n_gt, size_t inl, size_t gt_inl, double dsum_mm,
                        size_t me_n, double esum_mm, double wesum_mm, double wsum) {
  SceneVariantResult r;
  r.scene = scene;
  r.bin = bin;
  r.category = cat;
  r.variant = variant;
  ReconstructionCounts c;
  c.n_points = n;
  c.n_gt_points = n_gt;
  c.n_inliers = inl;
  c.n_outliers = n - inl;
  c.n_gt_inliers = gt_inl;
  c.inlier_distance_sum_m = dsum_mm * 1e-3;
  r.reconstruction = reconstructionFromCounts(c);
  UncertaintyCounts u;
  u.n = me_n;
  u.error_sum_m = esum_mm * 1e-3;
  u.weighted_error_sum_m = wesum_mm * 1e-3;
  u.weight_sum = wsum;
  r.uncertainty = uncertaintyFromCounts(u);
  return r;
}

// Two scenes per variant: a big one (1000 GT points) and a small one (100).
std::vector<SceneVariantResult> fixture() {
  return {
      make("a_full_matte", "full", "matte", "proposed", 1000, 1000, 990, 950, 198.0, 1100, 330.0, 100.0, 500.0),
      make("b_low_chrome", "low", "chrome", "proposed", 100, 100, 80, 70, 40.0, 120, 120.0, 10.0, 40.0),
      make("a_full_matte", "full", "matte", "bylow-const", 1000, 1000, 960, 940, 288.0, 1100, 440.0, 300.0, 800.0),
      make("b_low_chrome", "low", "chrome", "bylow-const", 100, 100, 70, 60, 42.0, 120, 144.0, 60.0, 50.0),
      make("c_full_chrome", "full", "chrome", "proposed", 500, 400, 390, 380, 117.0, 600, 240.0, 50.0, 250.0),
  };
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void checkGolden(const std::string& name, const std::string& text) {
  const fs::path path = fs::path(PROBGRASP_SOURCE_DIR) / "tests/eval/golden" / name;
  if (std::getenv("PROBGRASP_UPDATE_GOLDEN")) {
    std::ofstream(path) << text;
    GTEST_SKIP() << "golden file rewritten: " << path;
  }
  ASSERT_TRUE(fs::exists(path)) << path;
  EXPECT_EQ(text, readFile(path)) << "golden " << name;
}
}  // namespace

TEST(Table, PooledTotalSumsCountsAcrossScenes) {
  const auto rs = fixture();
  std::vector<const SceneVariantResult*> prop;
  for (const auto& r : rs)
    if (r.variant == "proposed") prop.push_back(&r);
  const auto m = aggregateReconstruction(prop, Aggregation::Pooled);
  // Inliers 990 + 80 + 390 = 1460, distance sum 198 + 40 + 117 = 355 mm.
  EXPECT_NEAR(m.point_distance_m, 355e-3 / 1460, 1e-15);
  // Outliers 10 + 20 + 110 = 140 over |S| = 1500.
  EXPECT_NEAR(m.outlier_fraction, 140.0 / 1500, 1e-15);
  EXPECT_NEAR(m.completeness, 1400.0 / 1500, 1e-15);
  EXPECT_NEAR(m.fscore, fscoreEq56(1400.0 / 1500, 140.0 / 1500), 1e-15);
  const auto u = aggregateUncertainty(prop, Aggregation::Pooled);
  EXPECT_NEAR(u.me_m, 690e-3 / 1820, 1e-15);
  EXPECT_NEAR(u.we_m, 160e-3 / 790, 1e-15);
}

TEST(Table, SceneMeanAveragesPerSceneValues) {
  const auto rs = fixture();
  std::vector<const SceneVariantResult*> prop;
  for (const auto& r : rs)
    if (r.variant == "proposed") prop.push_back(&r);
  const auto m = aggregateReconstruction(prop, Aggregation::SceneMean);
  EXPECT_NEAR(m.point_distance_m, (0.2e-3 + 0.5e-3 + 0.3e-3) / 3, 1e-15);
  EXPECT_NEAR(m.outlier_fraction, (0.01 + 0.2 + 110.0 / 400) / 3, 1e-15);
  const double f = (fscoreEq56(0.95, 0.01) + fscoreEq56(0.7, 0.2) + fscoreEq56(380.0 / 400, 110.0 / 400)) / 3;
  EXPECT_NEAR(m.fscore, f, 1e-15);
  const auto u = aggregateUncertainty(prop, Aggregation::SceneMean);
  EXPECT_NEAR(u.me_m, (0.3e-3 + 1e-3 + 0.4e-3) / 3, 1e-15);
}

TEST(Table, GoldenFiles) {
  const auto rs = fixture();
  for (auto kind : {TableKind::Reconstruction, TableKind::Uncertainty})
    for (auto [fmt, ext] :
         {std::pair{TableFormat::Markdown, "md"}, {TableFormat::Csv, "csv"}, {TableFormat::Latex, "tex"}}) {
      TableOptions o;
      o.kind = kind;
      o.format = fmt;
      const std::string name = std::string(kind == TableKind::Reconstruction ? "table4" : "table5") + "." + ext;
      checkGolden(name, renderTable(rs, o));
    }
}

TEST(Table, TotalRowPrintsPooledValues) {
  TableOptions o;
  const std::string t = renderTable(fixture(), o);
  // proposed Total point distance 355 / 1460 = 0.243 -> "0.24"; outliers 9.3 %.
  const auto total = t.substr(t.find("| Total"));
  EXPECT_NE(total.find("| 0.24 |"), std::string::npos) << total;
  EXPECT_NE(total.find("| 9.3 |"), std::string::npos) << total;
}

TEST(Table, OutputDoesNotDependOnInputOrder) {
  auto rs = fixture();
  TableOptions o;
  const std::string a = renderTable(rs, o);
  std::reverse(rs.begin(), rs.end());
  EXPECT_EQ(a, renderTable(rs, o));
  o.kind = TableKind::Uncertainty;
  o.format = TableFormat::Latex;
  const std::string b = renderTable(rs, o);
  std::rotate(rs.begin(), rs.begin() + 2, rs.end());
  EXPECT_EQ(b, renderTable(rs, o));
}

TEST(Table, BadOptionsAndEmptyInput) {
  EXPECT_THROW(parseTableKind("recon"), UsageError);
  EXPECT_THROW(parseTableFormat("html"), UsageError);
  EXPECT_THROW(parseAggregation("median"), UsageError);
  EXPECT_THROW(renderTable({}, {}), DataError);
  EXPECT_EQ(displayName("large_size"), "Large Size");
}
