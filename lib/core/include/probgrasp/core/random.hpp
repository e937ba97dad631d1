#pragma once
// Seeded randomness. Every random process takes a seed; sub-streams are derived by
// hashing (seed, stream id) with SplitMix64 so that parallel chunks get independent,
// thread-count-independent generators.
#include <cmath>
#include <cstdint>
#include <random>

namespace probgrasp {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

inline std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream) {
  return splitmix64(seed ^ splitmix64(stream + 0x632BE59BD9B4E019ULL));
}

using Rng = std::mt19937_64;

inline Rng makeRng(std::uint64_t seed, std::uint64_t stream = 0) { return Rng(deriveSeed(seed, stream)); }

/// Uniform double in [0, 1) from the top 53 bits (identical on every platform, unlike
/// std::uniform_real_distribution whose algorithm is implementation-defined).
inline double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

inline double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

/// Standard normal by Box-Muller on uniform01 (portable bytes across standard libraries).
inline double standardNormal(Rng& rng) {
  double u1 = uniform01(rng);
  while (u1 <= 0.0) u1 = uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
}

}  // namespace probgrasp
