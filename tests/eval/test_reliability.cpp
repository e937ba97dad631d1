// Reliability diagram, Brier score and decomposition (eval/reliability.hpp) against hand
// computations and brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/reliability.hpp"

namespace probgrasp::eval {
namespace {

TEST(Reliability, BinsAreHalfOpenAndTheLastIsClosed) {
  EXPECT_EQ(reliabilityBin(0.0, 10), 0u);
  EXPECT_EQ(reliabilityBin(0.0999, 10), 0u);
  EXPECT_EQ(reliabilityBin(0.1, 10), 1u);
  EXPECT_EQ(reliabilityBin(0.55, 10), 5u);
  EXPECT_EQ(reliabilityBin(0.95, 10), 9u);
  EXPECT_EQ(reliabilityBin(1.0, 10), 9u);
  EXPECT_EQ(reliabilityBin(0.5, 4), 2u);
}

// Forecasts at bin values: Murphy's identity holds exactly (no within-bin terms).
// By hand: BS = (0.05^2 + 0.15^2 + 0.85^2 + 0.05^2 + 0.05^2 + 0.55^2) / 6 = 1.055 / 6;
// bins 0 (0.05: 0/1), 1 (0.15: 1/2), 5 (0.55: 0/1), 9 (0.95: 2/2); base rate 1/2;
// REL = (0.0025 + 2 * 0.1225 + 0.3025 + 2 * 0.0025) / 6 = 0.555 / 6;
// RES = (0.25 + 0 + 0.25 + 2 * 0.25) / 6 = 1 / 6; UNC = 0.25.
TEST(Reliability, HandComputedBrierAndDecomposition) {
  const std::vector<double> f = {0.05, 0.15, 0.15, 0.95, 0.95, 0.55};
  const std::vector<bool> o = {false, false, true, true, true, false};
  const Reliability r = computeReliability(f, o);
  EXPECT_NEAR(r.brier.brier, 1.055 / 6, 1e-15);
  EXPECT_NEAR(r.brier.reliability, 0.555 / 6, 1e-15);
  EXPECT_NEAR(r.brier.resolution, 1.0 / 6, 1e-15);
  EXPECT_NEAR(r.brier.uncertainty, 0.25, 1e-15);
  EXPECT_NEAR(r.brier.within, 0.0, 1e-15);
  EXPECT_NEAR(r.brier.reliability - r.brier.resolution + r.brier.uncertainty, r.brier.brier, 1e-15);
  EXPECT_NEAR(r.brier.base_rate, 0.5, 1e-15);
  EXPECT_NEAR(r.brier.mean_forecast, 2.8 / 6, 1e-15);
  ASSERT_EQ(r.bins.size(), 10u);
  EXPECT_EQ(r.bins[1].n, 2u);
  EXPECT_EQ(r.bins[1].successes, 1u);
  EXPECT_NEAR(r.bins[1].mean_forecast, 0.15, 1e-15);
  EXPECT_NEAR(r.bins[1].observed.value, 0.5, 1e-15);
  EXPECT_EQ(r.bins[9].n, 2u);
  EXPECT_EQ(r.bins[2].n, 0u);
  EXPECT_NEAR(r.bins[3].lo, 0.3, 1e-15);
  EXPECT_NEAR(r.bins[3].hi, 0.4, 1e-15);
  // The bin's interval is the Wilson interval of its counts (1 of 2 at 95 %: 0.0945, 0.9055).
  EXPECT_NEAR(r.bins[1].observed.lo, 0.0945, 1e-4);
  EXPECT_NEAR(r.bins[1].observed.hi, 0.9055, 1e-4);
}

// Forecasts spread inside the bins: Murphy's three terms miss the within-bin variance and
// covariance (Stephenson et al. 2008); with them the sum is exact. The Brier score here is
// computed independently, by brute force.
TEST(Reliability, DecompositionWithinBinTermsCloseTheIdentity) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> f(500);
  std::vector<bool> o(500);
  double bs = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    f[i] = u(rng);
    o[i] = u(rng) < f[i] * f[i];  // miscalibrated on purpose
    bs += (f[i] - (o[i] ? 1 : 0)) * (f[i] - (o[i] ? 1 : 0));
  }
  bs /= static_cast<double>(f.size());
  const Reliability r = computeReliability(f, o);
  const BrierDecomposition& d = r.brier;
  EXPECT_NEAR(d.brier, bs, 1e-14);
  EXPECT_NEAR(d.reliability - d.resolution + d.uncertainty + d.within, bs, 1e-14);
  EXPECT_GT(std::abs(d.within), 1e-5);  // the spread is real here
  // Murphy's known error term: with bins of width 0.1, |within| <= WBV + 2 sqrt(WBV)
  // where WBV <= 0.1^2 / 4 (Cauchy-Schwarz on the covariance term).
  EXPECT_LT(std::abs(d.within), 0.0025 + 2 * std::sqrt(0.0025));
  // Brute-force REL and RES from the bins.
  double rel = 0, res = 0;
  for (const ReliabilityBin& b : r.bins) {
    size_t n = 0, k = 0;
    double fs = 0;
    for (size_t i = 0; i < f.size(); ++i)
      if (f[i] >= b.lo && (f[i] < b.hi || b.hi == 1.0)) {
        ++n;
        k += o[i] ? 1 : 0;
        fs += f[i];
      }
    ASSERT_EQ(n, b.n);
    if (!n) continue;
    const double ob = static_cast<double>(k) / n, fb = fs / n;
    rel += n * (fb - ob) * (fb - ob);
    res += n * (ob - d.base_rate) * (ob - d.base_rate);
  }
  EXPECT_NEAR(d.reliability, rel / f.size(), 1e-14);
  EXPECT_NEAR(d.resolution, res / f.size(), 1e-14);
}

TEST(Reliability, AucByHandAndAgainstAllPairs) {
  // Successes at 0.35 and 0.8, failures at 0.1 and 0.4: 3 of the 4 pairs ordered right.
  EXPECT_NEAR(rocAuc({0.1, 0.4, 0.35, 0.8}, {false, false, true, true}), 0.75, 1e-15);
  EXPECT_NEAR(rocAuc({0.5, 0.5}, {true, false}), 0.5, 1e-15);
  EXPECT_NEAR(rocAuc({0.5, 0.7}, {true, true}), 0.5, 1e-15);  // one class only
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> s(0, 6);  // many ties
  std::vector<double> x(200);
  std::vector<bool> y(200);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = s(rng);
    y[i] = s(rng) <= x[i];
  }
  double wins = 0, pairs = 0;
  for (size_t i = 0; i < x.size(); ++i)
    for (size_t j = 0; j < x.size(); ++j)
      if (y[i] && !y[j]) {
        pairs += 1;
        wins += x[i] > x[j] ? 1.0 : (x[i] == x[j] ? 0.5 : 0.0);
      }
  EXPECT_NEAR(rocAuc(x, y), wins / pairs, 1e-12);
}

TEST(Reliability, RankNormaliseUsesMidRanks) {
  const std::vector<double> r = rankNormalise({3.0, 1.0, 2.0, 2.0});  // ranks 4, 1, 2.5, 2.5
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR(r[0], 0.875, 1e-15);
  EXPECT_NEAR(r[1], 0.125, 1e-15);
  EXPECT_NEAR(r[2], 0.5, 1e-15);
  EXPECT_NEAR(r[3], 0.5, 1e-15);
  EXPECT_NEAR(rankNormalise({42.0})[0], 0.5, 1e-15);
}

TEST(Reliability, BadForecastsAreDataErrors) {
  EXPECT_THROW(computeReliability({0.5}, {true, false}), DataError);
  EXPECT_THROW(computeReliability({}, {}), DataError);
  EXPECT_THROW(computeReliability({1.2}, {true}), DataError);
  EXPECT_THROW(computeReliability({std::nan("")}, {true}), DataError);
}

nlohmann::json trial(const std::string& setup, const std::string& outcome, const nlohmann::json& grasp) {
  return {{"setup", setup}, {"policy", "x"}, {"outcome", outcome}, {"grasp", grasp}};
}

std::vector<std::string> csvRows(const std::string& csv) {
  std::vector<std::string> rows;
  std::istringstream in(csv);
  for (std::string l; std::getline(in, l);) rows.push_back(l);
  return rows;
}

TEST(Reliability, TableGroupsBySetupAndEvaluatorOverExecutedGrasps) {
  std::vector<nlohmann::json> t = {
      trial("single", "success", {{"p_fc", 0.95}, {"score", 0.95}}),
      trial("single", "failure", {{"p_fc", 0.15}, {"score", 0.15}}),
      trial("single", "abort", nullptr),  // not executed: left out
      trial("single", "success", {{"p_fc", 0.15}, {"score", 0.15}}),
      trial("single", "success", {{"p_fc", nullptr}, {"energy", 0.5}, {"score", 2.0}}),
      trial("single", "failure", {{"p_fc", nullptr}, {"energy", 1.0}, {"score", 1.0}}),
      trial("clutter", "failure", {{"p_fc", nullptr}, {"cluster_score", 0.3}, {"score", 0.3}}),
  };
  const std::vector<std::string> rows = csvRows(renderReliabilityTable(t, TableFormat::Csv));
  ASSERT_EQ(rows.size(), 1u + 3u * 11u);
  EXPECT_EQ(rows[0],
            "Setup,Evaluator,Forecast,Bin,n,Mean forecast,Observed,CI low,CI high,Brier,REL,RES,UNC,Within,AUC");
  // P_fc: BS = (0.05^2 + 0.15^2 + 0.85^2) / 3 = 0.7475 / 3; AUC: success 0.95 beats the
  // failure, success 0.15 ties it: (1 + 0.5) / 2.
  EXPECT_EQ(rows[11].rfind("single,probabilistic,P_fc,all,3,0.417,0.667,", 0), 0u) << rows[11];
  EXPECT_NE(rows[11].find(",0.2492,"), std::string::npos) << rows[11];
  EXPECT_EQ(rows[11].substr(rows[11].size() - 6), ",0.750") << rows[11];
  EXPECT_EQ(rows[2], "single,probabilistic,P_fc,0.10-0.20,2,0.150,0.500,0.095,0.905,,,,,,");
  EXPECT_EQ(rows[3], "single,probabilistic,P_fc,0.20-0.30,0,,,,,,,,,,");
  // The energy scores rank-normalised: 0.25 (failure) and 0.75 (success); BS = 0.0625.
  EXPECT_EQ(rows[22].rfind("single,antipodal-energy,rank(1/E_g),all,2,0.500,0.500,", 0), 0u) << rows[22];
  EXPECT_NE(rows[22].find(",0.0625,"), std::string::npos) << rows[22];
  EXPECT_EQ(rows[33].rfind("clutter,cluster,rank(eq 20),all,1,0.500,0.000,", 0), 0u) << rows[33];
  const std::string md = renderReliabilityTable(t, TableFormat::Markdown);
  EXPECT_NE(md.find("not probabilities"), std::string::npos);
  EXPECT_NE(renderReliabilityTable(t, TableFormat::Latex).find("\\begin{tabular}"), std::string::npos);
}

TEST(Reliability, TableErrors) {
  EXPECT_THROW(renderReliabilityTable({}, TableFormat::Csv), DataError);
  EXPECT_THROW(renderReliabilityTable({trial("single", "abort", nullptr)}, TableFormat::Csv), DataError);
  EXPECT_THROW(renderReliabilityTable({trial("single", "success", nullptr)}, TableFormat::Csv), DataError);
  EXPECT_THROW(renderReliabilityTable({trial("single", "success", {{"p_fc", nullptr}})}, TableFormat::Csv), DataError);
}

}  // namespace
}  // namespace probgrasp::eval
