#pragma once
// Force-closure probability look-up table: thesis 5.2, eq 98-106, THESIS-NOTES note 16.
//
// For a contact gradient g ~ N(mu_g, sigma_m^2 I) and a unit direction d (the contact
// line, see contactProbability), the table holds
//     P(angle(g, d) <= theta_f)                                   (eq 102, 106)
// as a function of the expected angle a = angle(mu_g, d) in [0, pi/4] (eq 104) and the
// ratio r = ||mu_g|| / sigma_m in (0, 10] (eq 105); the value depends on nothing else
// (rotation invariance, and scaling g by a positive factor leaves g/||g|| unchanged).
//
// Grid: n_angle nodes a_i = i * angle_max / (n_angle - 1) (i = 0..n_angle-1) and n_ratio
// nodes r_j = (j + 1) * ratio_max / n_ratio (j = 0..n_ratio-1), default 90 x 200. Each
// node is the fraction of `trials` seeded samples inside the cone. The samples are
// common random numbers: one set of standard-normal 3-vectors n_s (seed, stream 0) is
// shared by all nodes, g_s = r (sin a, 0, cos a) + n_s against d = (0, 0, 1). The table
// is therefore a smooth surface (neighbouring nodes share their sampling error), and one
// node equals nodeProbabilityMonteCarlo() with the same trials and seed.
//
// Look-up (probability()): bilinear between nodes. Between ratio 0 and the first ratio
// node it interpolates towards the exact ratio -> 0 limit, the uniform-sphere cap
// fraction (1 - cos theta_f) / 2. One rule outside the grid, for every caller (the CLI's
// `fc-lut --query`, contactProbability, pForceClosure and the grasp module's pair search;
// THESIS-NOTES note 16): a ratio above ratio_max reads as ratio_max (clampRatio: a
// better-observed gradient counts as the most certain one in the table; inside the cone the
// probability increases with the ratio, so this is the conservative reading), an angle
// beyond angle_max, a ratio <= 0 or NaN gives 0.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace probgrasp::stats {

struct FcLutParams {
  int n_angle = 90;                               ///< nodes over [0, angle_max_rad]
  double angle_max_rad = 0.78539816339744830962;  ///< pi/4 (eq 104)
  int n_ratio = 200;                              ///< nodes over (0, ratio_max]
  double ratio_max = 10.0;                        ///< eq 105 (dimensionless)
  std::uint64_t trials = 100000;                  ///< samples per node
  double friction_angle_deg = 25.0;               ///< theta_f (Table 9)
  std::uint64_t seed = 1;

  /// Throws UsageError naming the field.
  void validate() const;
};

/// P(angle(g, z) <= theta_f) for g = ratio (sin a, 0, cos a) + n, n ~ N(0, I), from
/// `trials` samples of stream 0 of `seed` (the table builder's own per-node code path).
double nodeProbabilityMonteCarlo(double angle_rad, double ratio, double friction_angle_rad, std::uint64_t trials,
                                 std::uint64_t seed);

class FcLut {
 public:
  /// Builds the table (parallel over angle rows; identical bytes for any thread count).
  static FcLut build(const FcLutParams& params);
  /// Reads a file written by save(). Throws DataError naming the file and the field on a
  /// bad magic, version, header, size or checksum.
  static FcLut load(const std::filesystem::path& path);
  /// Versioned binary file: magic, version, JSON header, float32 values (little endian).
  /// Written atomically.
  void save(const std::filesystem::path& path) const;

  /// Bilinear look-up with the one outside-the-grid rule of the file comment. Thread-safe.
  inline float probability(double angle_rad, double ratio) const;
  /// The above-grid rule: min(ratio, ratio_max); NaN and values <= 0 pass unchanged (they
  /// read 0). probability() applies it; callers precomputing ratios use the same function.
  double clampRatio(double ratio) const { return ratio > params_.ratio_max ? params_.ratio_max : ratio; }

  float node(int i, int j) const { return values_[static_cast<size_t>(i) * params_.n_ratio + j]; }
  double angleAt(int i) const { return i * params_.angle_max_rad / (params_.n_angle - 1); }
  double ratioAt(int j) const { return (j + 1) * params_.ratio_max / params_.n_ratio; }
  /// (1 - cos theta_f) / 2, the ratio -> 0 limit used below the first ratio node.
  double zeroRatioLimit() const { return zero_limit_; }
  const FcLutParams& params() const { return params_; }
  const std::vector<float>& values() const { return values_; }
  /// The file's JSON header (grid, trials, friction angle, seed, checksum).
  nlohmann::json header() const;

  /// A table from given node values (row-major [angle][ratio]); for tests and tools.
  FcLut(const FcLutParams& params, std::vector<float> values);

 private:
  void prepare();
  FcLutParams params_;
  std::vector<float> values_;
  float zero_limit_ = 0;
  double inv_da_ = 0, inv_dr_ = 0;
};

/// P(angle(g, d) <= theta_f) for g ~ N(mu_g, Sigma_g) with the simplification of eq 103
/// (Sigma_g ~ sigma_m^2 I, sigma_m = the largest standard deviation: the largest
/// eigenvalue of Sigma_g, which is max(sigma_1, sigma_2, sigma_3) for the diagonal
/// covariance of eq 92). `d` need not be normalized. 0 for a zero gradient mean; a zero
/// covariance is an infinite ratio (clamped like every ratio above the grid).
double contactProbability(const FcLut& lut, const Eigen::Vector3d& mu_g, const Eigen::Matrix3d& Sigma_g,
                          const Eigen::Vector3d& d);

/// Eq 97-98 for a contact pair: the product of both sides' probabilities. The gradients
/// are TSDF gradients, which point out of the object (the TSDF is positive in free space,
/// THESIS-NOTES note 1), so contact 1's gradient is compared with the direction p1 - p2
/// and contact 2's with p2 - p1 (eq 97, 11: each outward normal must lie within theta_f
/// of the line pointing away from the other contact). Eq 98 as printed uses p = p2 - p1
/// for both sides; taken literally that would require both outward normals to point the
/// same way, which no antipodal grasp satisfies, so eq 97's signs are used.
double pForceClosure(const FcLut& lut, const Eigen::Vector3d& p1, const Eigen::Vector3d& g1,
                     const Eigen::Matrix3d& Sigma1, const Eigen::Vector3d& p2, const Eigen::Vector3d& g2,
                     const Eigen::Matrix3d& Sigma2);

// ---- inline look-up ----
inline float FcLut::probability(double angle_rad, double ratio) const {
  ratio = clampRatio(ratio);
  // Written so that NaN fails every comparison and lands in "outside".
  if (!(angle_rad >= 0.0 && angle_rad <= params_.angle_max_rad && ratio > 0.0 && ratio <= params_.ratio_max))
    return 0.0f;
  const int na = params_.n_angle, nr = params_.n_ratio;
  const double fa = angle_rad * inv_da_;
  int i = static_cast<int>(fa);
  if (i > na - 2) i = na - 2;
  const double wa = fa - i;
  const double fr = ratio * inv_dr_ - 1.0;  // node j sits at fr = j
  const float* row0 = values_.data() + static_cast<size_t>(i) * nr;
  const float* row1 = row0 + nr;
  if (fr < 0.0) {  // between the ratio -> 0 limit and the first node
    const double wr = fr + 1.0;
    const double v0 = row0[0] * (1.0 - wa) + row1[0] * wa;
    return static_cast<float>(zero_limit_ * (1.0 - wr) + v0 * wr);
  }
  int j = static_cast<int>(fr);
  if (j > nr - 2) j = nr - 2;
  const double wr = fr - j;
  const double top = row0[j] * (1.0 - wr) + row0[j + 1] * wr;
  const double bottom = row1[j] * (1.0 - wr) + row1[j + 1] * wr;
  return static_cast<float>(top * (1.0 - wa) + bottom * wa);
}

}  // namespace probgrasp::stats
