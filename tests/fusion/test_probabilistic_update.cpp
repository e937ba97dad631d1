// Alg 2 against the independent reference states in tests/data/golden, and
// against direct batch computations (eq 42 with known variances; eq 26; eq 33-34).
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/random.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "repo_data.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

TEST(ProbabilisticUpdate, MatchesGoldenStatesInDoubleAndFloat) {
  const nlohmann::json j = probgrasp::test_support::goldenJson("alg2_updates.json");
  ASSERT_GE(j["sequences"].size(), 5u);
  for (const auto& seq : j["sequences"]) {
    auto d = ProbabilisticState<double>::prior(seq["tau0_sq"], seq["v0"]);
    auto f = ProbabilisticState<float>::prior(seq["tau0_sq"].get<float>(), seq["v0"].get<float>());
    for (size_t i = 0; i < seq["t"].size(); ++i) {
      const double t = seq["t"][i], s2 = seq["sigma_sq"][i];
      probabilisticUpdate(d, t, s2);
      probabilisticUpdate(f, static_cast<float>(t), static_cast<float>(s2));
      const auto& ref = seq["states"][i];
      for (auto [name, got, gotf] :
           {std::tuple{"mu", d.mu, double(f.mu)}, std::tuple{"tau_sq", d.tau_sq, double(f.tau_sq)},
            std::tuple{"v", d.v, double(f.v)}, std::tuple{"W", d.W, double(f.W)}}) {
        const double want = ref[name];
        EXPECT_NEAR(got, want, 1e-12 * std::max(1.0, std::abs(want))) << seq["name"] << " step " << i << " " << name;
        EXPECT_NEAR(gotf, want, 2e-5 * std::max(1.0, std::abs(want))) << seq["name"] << " step " << i << " " << name;
      }
    }
  }
}

TEST(ProbabilisticUpdate, WithV0ZeroEqualsBatchInverseVarianceWeighting) {
  // v0 = 0 freezes tau^2 = tau0^2: then mu is eq 42 with rho_j = 1/(sigma_j^2 + tau0^2).
  Rng rng = makeRng(5);
  const double tau0 = 0.04;
  auto s = ProbabilisticState<double>::prior(tau0, 0.0);
  double num = 0, den = 0;
  for (int i = 0; i < 60; ++i) {
    const double sigma_sq = uniform(rng, 0.001, 0.2);
    const double t = 0.1 + std::sqrt(sigma_sq + tau0) * standardNormal(rng);
    probabilisticUpdate(s, t, sigma_sq);
    num += t / (sigma_sq + tau0);
    den += 1 / (sigma_sq + tau0);
  }
  EXPECT_NEAR(s.mu, num / den, 1e-13);
  EXPECT_NEAR(s.W, den, 1e-10);
  EXPECT_EQ(s.tau_sq, tau0);
  EXPECT_EQ(s.v, 0.0);
}

TEST(ProbabilisticUpdate, NegativeTauIsKeptSignedButClippedInWeights) {
  auto s = ProbabilisticState<double>::prior(0.01, 1.0);
  probabilisticUpdate(s, 0.0, 0.5);  // t* = 0 pulls tau^2 below zero
  EXPECT_LT(s.tau_sq, 0.0);
  const double W_before = s.W;
  probabilisticUpdate(s, 0.0, 0.5);
  EXPECT_NEAR(s.W - W_before, 1.0 / 0.5, 1e-15);  // rho = 1/(sigma^2 + max(tau^2, 0))
}

TEST(InverseVarianceUpdate, EqualsClosedFormPosterior) {
  // Eq 33-34 from a flat prior: mu = sum(t/s2)/sum(1/s2), var = 1/sum(1/s2).
  double mu = 0, W = 0, num = 0, den = 0;
  Rng rng = makeRng(11);
  for (int i = 0; i < 40; ++i) {
    const double s2 = uniform(rng, 0.01, 1.0), t = uniform(rng, -1, 1);
    inverseVarianceUpdate(mu, W, t, s2);
    num += t / s2;
    den += 1 / s2;
    // eq 33-34 in their printed form with sigma_{i-1}^2 = 1/W_{i-1}
  }
  EXPECT_NEAR(mu, num / den, 1e-13);
  EXPECT_NEAR(1.0 / W, 1.0 / den, 1e-15);
  // The printed recursion (eq 33/34) step by step from a known prior.
  double m = 0.2, var = 0.5;
  const double t = -0.1, s2 = 0.3;
  const double m33 = (m * s2 + t * var) / (s2 + var), v34 = s2 * var / (s2 + var);
  double mu2 = m, W2 = 1 / var;
  inverseVarianceUpdate(mu2, W2, t, s2);
  EXPECT_NEAR(mu2, m33, 1e-15);
  EXPECT_NEAR(1 / W2, v34, 1e-15);
}

TEST(WeightedAverageUpdate, UnitWeightsGiveTheMean) {
  double mu = 0, W = 0;
  for (double t : {0.1, 0.2, 0.6}) weightedAverageUpdate(mu, W, t, 1.0);
  EXPECT_NEAR(mu, 0.3, 1e-15);
  EXPECT_EQ(W, 3.0);
}
