#pragma once
// The reconstruction and uncertainty metrics of thesis 3.3.1 (eq 56, Tables 4-5, Fig 28;
// THESIS-NOTES note 7) and Tanks-and-Temples-style precision / recall / F.
//
// Conventions (SI inside, metres; the JSON layer converts to mm / %):
//  * S^ = reconstruction, S = ground-truth reconstruction, both already masked to the
//    points within the object distance of a ground-truth mesh (object_mask.hpp).
//  * Correspondences S^ -> S: nearest neighbour; inlier when distance < inlier threshold
//    (strictly less, "smaller 2 millimeters").
//  * point distance = mean distance over the inliers of S^ -> S.
//  * outlier fraction o = #outliers(S^ -> S) / |S| (as printed: relative to |S|, so o can
//    exceed 1; then r = 1 - o < 0 and F follows eq 56 as printed).
//  * completeness sc = #inliers(S -> S^) / |S|.
//  * F = 2 sc r / (sc + r), r = 1 - o (eq 56); 0 when sc + r == 0.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace probgrasp::eval {

/// Raw counts kept so that several scenes can be pooled exactly (Total rows).
struct ReconstructionCounts {
  size_t n_points = 0;               ///< |S^|
  size_t n_gt_points = 0;            ///< |S|
  size_t n_inliers = 0;              ///< S^ -> S correspondences < threshold
  size_t n_outliers = 0;             ///< |S^| - n_inliers
  size_t n_gt_inliers = 0;           ///< S -> S^ correspondences < threshold
  double inlier_distance_sum_m = 0;  ///< sum of the inlier distances

  ReconstructionCounts& operator+=(const ReconstructionCounts& o);
};

struct ReconstructionMetrics {
  ReconstructionCounts counts;
  double point_distance_m = 0;  ///< NaN when there are no inliers
  double outlier_fraction = 0;  ///< o (NaN when |S| = 0)
  double completeness = 0;      ///< sc (NaN when |S| = 0)
  double fscore = 0;            ///< eq 56
};

/// Metrics from counts (used for one scene and for pooled rows alike).
ReconstructionMetrics reconstructionFromCounts(const ReconstructionCounts& c);

/// eq 56 from sc and o.
double fscoreEq56(double completeness, double outlier_fraction);

/// Computes eq 56 and friends for S^ (`rec`) against S (`gt`).
ReconstructionMetrics reconstructionMetrics(const std::vector<Eigen::Vector3f>& rec,
                                            const std::vector<Eigen::Vector3f>& gt, double inlier_threshold_m);

/// Sums kept for pooling ME / WE over scenes.
struct UncertaintyCounts {
  size_t n = 0;                     ///< points with an error
  double error_sum_m = 0;           ///< sum_i e_i
  double weighted_error_sum_m = 0;  ///< sum_i e_i / sigma_i
  double weight_sum = 0;            ///< sum_i 1 / sigma_i
  UncertaintyCounts& operator+=(const UncertaintyCounts& o);
};

struct UncertaintyMetrics {
  UncertaintyCounts counts;
  double me_m = 0;  ///< ME = sum e_i / N (3.3.1)
  double we_m = 0;  ///< WE = sum (e_i / sigma_i) / sum (1 / sigma_i) (3.3.1)
  double we_over_me = 0;
};

UncertaintyMetrics uncertaintyFromCounts(const UncertaintyCounts& c);

/// ME and WE (thesis 3.3.1, Table 5) from per-point errors e_i [m] and point
/// uncertainties sigma_i = sqrt(1 / min(W1, W2)) (note 5). A point with sigma = +inf
/// (W = 0) has weight 0: it counts in ME but not in WE. sigma <= 0 or NaN is a DataError.
UncertaintyMetrics uncertaintyMetrics(const std::vector<double>& errors_m, const std::vector<double>& sigma);

/// One bin of the Fig 28 curve: x = 1/sigma_p, y = error.
struct ErrorSigmaBin {
  double inv_sigma_lo = 0, inv_sigma_hi = 0;
  size_t count = 0;
  /// Quantiles of the errors in the bin [m] (linear interpolation between order
  /// statistics); NaN for an empty bin.
  double median_m = 0, q375_m = 0, q625_m = 0, q25_m = 0, q75_m = 0;
};

struct ErrorSigmaParams {
  int bins = 16;                ///< equal-width bins over 1/sigma_p
  double trim_fraction = 0.05;  ///< drop this fraction of the smallest and of the largest sigma_p
};

/// Fig 28: sort the points by sigma_p, drop the floor(trim * N) smallest and the
/// floor(trim * N) largest (ties broken by input order), split the remaining range of
/// 1/sigma_p into `bins` equal intervals [lo, hi) (the last one closed) and give per bin
/// the median, q37.5-q62.5 (inner 25 %) and q25-q75 (inner 50 %) of the error. Points
/// with sigma = inf take part in the ranking (as the largest sigma). Returns an empty
/// vector when fewer than 1 point remains.
std::vector<ErrorSigmaBin> errorVersusSigma(const std::vector<double>& errors_m, const std::vector<double>& sigma,
                                            const ErrorSigmaParams& p = {});

/// Tanks-and-Temples style scores at one distance threshold.
struct PrecisionRecall {
  double threshold_m = 0;
  double precision = 0;  ///< fraction of S^ points closer than threshold to S
  double recall = 0;     ///< fraction of S points closer than threshold to S^
  double fscore = 0;     ///< 2 P R / (P + R), 0 when P + R = 0
};

/// Voxel-grid downsampling: one point per occupied voxel (the centroid of its points),
/// voxels of edge `voxel_m` aligned at the origin, output ordered by voxel key.
std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel_m);

/// Downsamples both clouds to `voxel_m` (skipped when voxel_m <= 0), then precision /
/// recall / F at each threshold (strictly less than the threshold counts as a match).
std::vector<PrecisionRecall> tanksAndTemples(const std::vector<Eigen::Vector3f>& rec,
                                             const std::vector<Eigen::Vector3f>& gt,
                                             const std::vector<double>& thresholds_m, double voxel_m);

/// JSON forms in the units of the results file (mm, %), NaN written as null.
nlohmann::json toJson(const ErrorSigmaBin& b);
nlohmann::json toJson(const PrecisionRecall& p);

}  // namespace probgrasp::eval
