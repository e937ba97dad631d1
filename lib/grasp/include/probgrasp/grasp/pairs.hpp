#pragma once
// Contact pairs (thesis 5.2, eq 97-107; 2.1.6 conditions 1 and 3).
//
// Probabilistic pairs: every unordered pair (a < b) with min_width <= ||p_a - p_b|| <=
// max_width and P_fc = stats::pForceClosure(...) > p_threshold (eq 107). The accelerated
// search returns exactly the brute-force set in the same order: it hashes the contacts
// into a uniform grid and, for each contact a, visits only the cells that intersect the
// cone of half-angle angle_max (the LUT's largest expected angle, outside which P = 0)
// around -normal_a up to max_width, and rejects by single-side probability (each side's
// probability must exceed p_threshold, since the other factor is <= 1) before the product.
// The brute force evaluates stats::contactProbability per side (the golden-tested path);
// the accelerated search precomputes ||mu_g|| and sigma_m per contact and repeats the same
// floating-point operations, so both give bit-identical p_a, p_b and p_fc = p_a * p_b.
// The cone of a contact is bounded from its own table row: for its ratio, the largest
// expected angle at which the table can exceed p_threshold (<= angle_max).
//
// Deterministic pairs (antipodal baselines, eq 11 with the normals, no uncertainty):
// n_a . (p_a - p_b)/|.| > cos(theta_f) and n_b . (p_b - p_a)/|.| > cos(theta_f).
#include <cstdint>
#include <vector>

#include "probgrasp/grasp/contacts.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::grasp {

struct ContactPair {
  std::uint32_t a = 0, b = 0;  ///< indices into the contact list, a < b
  float p_fc = 0;              ///< eq 98 (1 for deterministic antipodal pairs)
  float p_a = 0, p_b = 0;      ///< the two sides' probabilities (eq 102)
  float width_m = 0;           ///< ||p_a - p_b||
};

struct PairParams {
  double max_width_m = 0.08;  ///< the gripper's maximum opening
  double min_width_m = 0.0;
  double p_threshold = 0.85;                        ///< eq 107 P_thr
  double friction_angle_rad = 0.43633231299858238;  ///< 25 deg, deterministic pairs only
};

struct PairStats {
  size_t candidates_visited = 0;  ///< pairs whose probability was evaluated
  size_t kept = 0;
};

/// Reference O(n^2) search (tests, benchmarks).
std::vector<ContactPair> findPairsBruteForce(const std::vector<Contact>& c, const stats::FcLut& lut,
                                             const PairParams& p, PairStats* stats = nullptr);
/// Accelerated search; the same pairs in the same order as findPairsBruteForce.
std::vector<ContactPair> findPairs(const std::vector<Contact>& c, const stats::FcLut& lut, const PairParams& p,
                                   PairStats* stats = nullptr);
/// The largest P_fc (as ContactPair::p_fc holds it) over every pair within
/// [min_width, max_width], whatever p_threshold says; 0 when no pair has P_fc > 0.
/// `at_least`, a P_fc known to be reached (e.g. the best pair that passed), only narrows
/// the search: the result is max(at_least, the true maximum). Sequential and exact (the
/// same per-side operations as findPairs; tested against the brute force).
float bestPairProbability(const std::vector<Contact>& c, const stats::FcLut& lut, const PairParams& p,
                          float at_least = 0.f);
float bestPairProbabilityBruteForce(const std::vector<Contact>& c, const stats::FcLut& lut, const PairParams& p);
/// Eq 11 pairs with the normals (no uncertainty), width in [min, max]; sorted (a, b).
std::vector<ContactPair> findAntipodalPairs(const std::vector<Contact>& c, const PairParams& p,
                                            PairStats* stats = nullptr);

}  // namespace probgrasp::grasp
