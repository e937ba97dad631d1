// addOnesSequentially against the loop it stands for, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "probgrasp/core/exact_ones.hpp"

TEST(ExactOnes, EqualsTheSequentialLoopBitForBit) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  int checked = 0;
  for (int t = 0; t < 4000; ++t) {
    // Starts with fractional bits everywhere, across binade boundaries (powers of two).
    double x = t % 4 == 0 ? frac(rng) : std::ldexp(1.0, t % 16) * (1.0 + frac(rng)) - frac(rng) * 3.0;
    if (x < 0) x = -x;
    const size_t m = static_cast<size_t>(rng() % (t % 10 == 0 ? 70000 : 300));
    double ref = x;
    for (size_t i = 0; i < m; ++i) ref += 1.0;
    const double got = probgrasp::addOnesSequentially(x, m);
    ASSERT_EQ(got, ref) << "x " << x << " m " << m;
    ++checked;
  }
  EXPECT_EQ(checked, 4000);
  // Exactly on and just below a power of two.
  for (const double x : {0.0, 1.0, 2.0, 1023.75, 1024.0, 16383.999999999998, 32767.5}) {
    double ref = x;
    for (int i = 0; i < 40000; ++i) ref += 1.0;
    EXPECT_EQ(probgrasp::addOnesSequentially(x, 40000), ref) << x;
  }
}
