// eq 56 and the metrics of thesis 3.3.1 (note 7); Fig 28 binning; Tanks-and-Temples scores.
#include "probgrasp/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/eval/nearest.hpp"

namespace probgrasp::eval {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json numberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

ReconstructionCounts& ReconstructionCounts::operator+=(const ReconstructionCounts& o) {
  n_points += o.n_points;
  n_gt_points += o.n_gt_points;
  n_inliers += o.n_inliers;
  n_outliers += o.n_outliers;
  n_gt_inliers += o.n_gt_inliers;
  inlier_distance_sum_m += o.inlier_distance_sum_m;
  return *this;
}

double fscoreEq56(double sc, double o) {
  if (!std::isfinite(sc) || !std::isfinite(o)) return kNaN;
  const double r = 1.0 - o;  // eq 56
  const double denom = sc + r;
  if (denom == 0.0) return 0.0;
  return 2.0 * sc * r / denom;
}

ReconstructionMetrics reconstructionFromCounts(const ReconstructionCounts& c) {
  ReconstructionMetrics m;
  m.counts = c;
  m.point_distance_m = c.n_inliers ? c.inlier_distance_sum_m / static_cast<double>(c.n_inliers) : kNaN;
  if (c.n_gt_points == 0) {
    m.outlier_fraction = kNaN;
    m.completeness = kNaN;
  } else {
    const double n = static_cast<double>(c.n_gt_points);
    m.outlier_fraction = static_cast<double>(c.n_outliers) / n;  // note 7: relative to |S|
    m.completeness = static_cast<double>(c.n_gt_inliers) / n;
  }
  m.fscore = fscoreEq56(m.completeness, m.outlier_fraction);
  return m;
}

ReconstructionMetrics reconstructionMetrics(const std::vector<Eigen::Vector3f>& rec,
                                            const std::vector<Eigen::Vector3f>& gt, double thr) {
  if (!(thr > 0)) throwUsageError("inlier_threshold_m", "must be > 0");
  ReconstructionCounts c;
  c.n_points = rec.size();
  c.n_gt_points = gt.size();
  if (!rec.empty() && !gt.empty()) {
    const std::vector<double> d = nearestDistances(rec, gt);  // S^ -> S
    for (double v : d) {
      if (v < thr) {
        ++c.n_inliers;
        c.inlier_distance_sum_m += v;
      }
    }
    const std::vector<double> back = nearestDistances(gt, rec);  // S -> S^
    c.n_gt_inliers = static_cast<size_t>(std::count_if(back.begin(), back.end(), [&](double v) { return v < thr; }));
  }
  c.n_outliers = c.n_points - c.n_inliers;
  return reconstructionFromCounts(c);
}

UncertaintyCounts& UncertaintyCounts::operator+=(const UncertaintyCounts& o) {
  n += o.n;
  error_sum_m += o.error_sum_m;
  weighted_error_sum_m += o.weighted_error_sum_m;
  weight_sum += o.weight_sum;
  return *this;
}

UncertaintyMetrics uncertaintyFromCounts(const UncertaintyCounts& c) {
  UncertaintyMetrics m;
  m.counts = c;
  m.me_m = c.n ? c.error_sum_m / static_cast<double>(c.n) : kNaN;
  m.we_m = c.weight_sum > 0 ? c.weighted_error_sum_m / c.weight_sum : kNaN;
  m.we_over_me = (std::isfinite(m.me_m) && std::isfinite(m.we_m) && m.me_m > 0) ? m.we_m / m.me_m : kNaN;
  return m;
}

namespace {
void checkSigma(const std::vector<double>& errors, const std::vector<double>& sigma) {
  if (errors.size() != sigma.size())
    throwDataError(
        "", "sigma",
        "expected one sigma per error (" + std::to_string(errors.size()) + "), got " + std::to_string(sigma.size()));
  for (size_t i = 0; i < sigma.size(); ++i) {
    if (!(sigma[i] > 0))
      throwDataError("", "sigma[" + std::to_string(i) + "]", "must be > 0 (got " + std::to_string(sigma[i]) + ")");
    if (!std::isfinite(errors[i]) || errors[i] < 0)
      throwDataError("", "error[" + std::to_string(i) + "]", "must be finite and >= 0");
  }
}
}  // namespace

UncertaintyMetrics uncertaintyMetrics(const std::vector<double>& errors, const std::vector<double>& sigma) {
  checkSigma(errors, sigma);
  UncertaintyCounts c;
  for (size_t i = 0; i < errors.size(); ++i) {
    ++c.n;
    c.error_sum_m += errors[i];
    const double w = 1.0 / sigma[i];  // 1 / sigma_p = sqrt(min(W1, W2)); 0 for sigma = inf
    c.weighted_error_sum_m += errors[i] * w;
    c.weight_sum += w;
  }
  return uncertaintyFromCounts(c);
}

std::vector<ErrorSigmaBin> errorVersusSigma(const std::vector<double>& errors, const std::vector<double>& sigma,
                                            const ErrorSigmaParams& p) {
  checkSigma(errors, sigma);
  if (p.bins < 1) throwUsageError("error_vs_sigma.bins", "must be >= 1");
  if (!(p.trim_fraction >= 0 && p.trim_fraction < 0.5))
    throwUsageError("error_vs_sigma.trim_fraction", "must be in [0, 0.5)");
  const size_t n = errors.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return sigma[a] < sigma[b]; });
  const auto drop = static_cast<size_t>(std::floor(p.trim_fraction * static_cast<double>(n)));
  if (n <= 2 * drop) return {};
  std::vector<size_t> kept(order.begin() + static_cast<std::ptrdiff_t>(drop),
                           order.end() - static_cast<std::ptrdiff_t>(drop));
  // x = 1 / sigma_p; kept is sorted by increasing sigma, i.e. decreasing x.
  const double x_hi = 1.0 / sigma[kept.front()];
  const double x_lo = 1.0 / sigma[kept.back()];
  const double width = (x_hi - x_lo) / p.bins;
  std::vector<std::vector<double>> values(static_cast<size_t>(p.bins));
  for (size_t i : kept) {
    const double x = 1.0 / sigma[i];
    int b = width > 0 ? static_cast<int>(std::floor((x - x_lo) / width)) : 0;
    b = std::clamp(b, 0, p.bins - 1);
    values[static_cast<size_t>(b)].push_back(errors[i]);
  }
  std::vector<ErrorSigmaBin> out(static_cast<size_t>(p.bins));
  for (int b = 0; b < p.bins; ++b) {
    ErrorSigmaBin& o = out[static_cast<size_t>(b)];
    o.inv_sigma_lo = x_lo + b * width;
    o.inv_sigma_hi = b + 1 == p.bins ? x_hi : x_lo + (b + 1) * width;
    const auto& v = values[static_cast<size_t>(b)];
    o.count = v.size();
    if (v.empty()) {
      o.median_m = o.q375_m = o.q625_m = o.q25_m = o.q75_m = kNaN;
    } else {
      o.median_m = quantile(v, 0.5);
      o.q375_m = quantile(v, 0.375);
      o.q625_m = quantile(v, 0.625);
      o.q25_m = quantile(v, 0.25);
      o.q75_m = quantile(v, 0.75);
    }
  }
  return out;
}

std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel_m) {
  if (!(voxel_m > 0)) throwUsageError("voxel_m", "must be > 0");
  struct Entry {
    std::int64_t x, y, z;
    size_t i;
  };
  std::vector<Entry> e;
  e.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = points[i].cast<double>() / voxel_m;
    if (!q.allFinite()) throwDataError("", "point[" + std::to_string(i) + "]", "not finite");
    e.push_back({static_cast<std::int64_t>(std::floor(q.x())), static_cast<std::int64_t>(std::floor(q.y())),
                 static_cast<std::int64_t>(std::floor(q.z())), i});
  }
  std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.i < b.i;
  });
  std::vector<Eigen::Vector3f> out;
  for (size_t k = 0; k < e.size();) {
    size_t j = k;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (j < e.size() && e[j].x == e[k].x && e[j].y == e[k].y && e[j].z == e[k].z)
      sum += points[e[j++].i].cast<double>();
    out.push_back((sum / static_cast<double>(j - k)).cast<float>());
    k = j;
  }
  return out;
}

std::vector<PrecisionRecall> tanksAndTemples(const std::vector<Eigen::Vector3f>& rec,
                                             const std::vector<Eigen::Vector3f>& gt,
                                             const std::vector<double>& thresholds, double voxel_m) {
  const std::vector<Eigen::Vector3f> r = voxel_m > 0 ? voxelDownsample(rec, voxel_m) : rec;
  const std::vector<Eigen::Vector3f> g = voxel_m > 0 ? voxelDownsample(gt, voxel_m) : gt;
  std::vector<double> d_rg, d_gr;
  if (!r.empty() && !g.empty()) {
    d_rg = nearestDistances(r, g);
    d_gr = nearestDistances(g, r);
  }
  std::vector<PrecisionRecall> out;
  for (double t : thresholds) {
    if (!(t > 0)) throwUsageError("tt_thresholds_m", "must be > 0");
    PrecisionRecall pr;
    pr.threshold_m = t;
    const auto below = [t](const std::vector<double>& d) {
      return static_cast<double>(std::count_if(d.begin(), d.end(), [t](double v) { return v < t; }));
    };
    pr.precision = r.empty() ? kNaN : (g.empty() ? 0.0 : below(d_rg) / static_cast<double>(r.size()));
    pr.recall = g.empty() ? kNaN : (r.empty() ? 0.0 : below(d_gr) / static_cast<double>(g.size()));
    if (std::isfinite(pr.precision) && std::isfinite(pr.recall))
      pr.fscore = pr.precision + pr.recall > 0 ? 2 * pr.precision * pr.recall / (pr.precision + pr.recall) : 0.0;
    else
      pr.fscore = kNaN;
    out.push_back(pr);
  }
  return out;
}

nlohmann::json toJson(const ErrorSigmaBin& b) {
  return {{"inv_sigma_lo", b.inv_sigma_lo},
          {"inv_sigma_hi", b.inv_sigma_hi},
          {"count", b.count},
          {"median_mm", numberOrNull(b.median_m * 1e3)},
          {"q375_mm", numberOrNull(b.q375_m * 1e3)},
          {"q625_mm", numberOrNull(b.q625_m * 1e3)},
          {"q25_mm", numberOrNull(b.q25_m * 1e3)},
          {"q75_mm", numberOrNull(b.q75_m * 1e3)}};
}

nlohmann::json toJson(const PrecisionRecall& p) {
  return {{"threshold_mm", p.threshold_m * 1e3},
          {"precision_pct", numberOrNull(p.precision * 100)},
          {"recall_pct", numberOrNull(p.recall * 100)},
          {"fscore_pct", numberOrNull(p.fscore * 100)}};
}

}  // namespace probgrasp::eval
