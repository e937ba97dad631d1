// Ground-truth-free quality of a hand-eye solution (issue 18): the leave-one-view-out
// prediction of each view's target pose, and the target-pose spread over the views.
#include <algorithm>
#include <cmath>

#include "handeye_fit.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::calib::detail {

HandEyeCheck checkSolution(const std::vector<HandEyeObservation>& views, const HandEyeFit& full,
                           const HandEyeFitter& fit, HandEyeMode mode) {
  constexpr double kRadToDeg = 180.0 / M_PI;
  HandEyeCheck c;
  // Spread of Y_i = M_i^-1 X T_C_T_i about the chordal mean (one value per view).
  {
    const std::vector<Transform> pnp = pnpPoses(views, full.k);
    std::vector<Transform> ys;
    for (size_t i = 0; i < views.size(); ++i) ys.push_back(chainMiddle(views[i], mode).inverse() * full.X * pnp[i]);
    const Transform mean = averageTransforms(ys);
    double sr = 0, st = 0;
    for (const auto& y : ys) sr += std::pow(rotationAngle(y, mean), 2), st += std::pow(translationDistance(y, mean), 2);
    c.spread_rotation_deg = std::sqrt(sr / ys.size()) * kRadToDeg;
    c.spread_translation_m = std::sqrt(st / ys.size());
  }
  // Leave one out: the closed forms need 3 views, so the check needs 4.
  if (views.size() < 4) return c;
  double rot = 0, trans = 0;
  for (size_t j = 0; j < views.size(); ++j) {
    std::vector<HandEyeObservation> rest;
    for (size_t i = 0; i < views.size(); ++i)
      if (i != j) rest.push_back(views[i]);
    try {
      const HandEyeFit f = fit(rest);
      const Transform predicted = f.X.inverse() * chainMiddle(views[j], mode) * f.Y;
      const double rms =
          std::sqrt(sumSquaredError(views[j], predicted, f.k) / static_cast<double>(views[j].object_points.size()));
      const Transform own = solveTargetPose(views[j].image_points, views[j].object_points, f.k, views[j].source);
      c.lovo_view_rms_px.push_back(rms);
      rot += rotationAngle(own, predicted) * kRadToDeg;
      trans += translationDistance(own, predicted);
    } catch (const DataError&) {
      return HandEyeCheck{0, 0, 0, 0, 0, {}, c.spread_rotation_deg, c.spread_translation_m};  // a fold failed: no check
    }
  }
  c.n_views = views.size();
  const double n = static_cast<double>(views.size());
  double s = 0;
  for (double v : c.lovo_view_rms_px) s += v;
  c.lovo_rms_px = s / n;
  std::vector<double> sorted = c.lovo_view_rms_px;
  std::sort(sorted.begin(), sorted.end());
  const size_t m = sorted.size() / 2;
  c.lovo_median_rms_px = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  c.lovo_rotation_deg = rot / n;
  c.lovo_translation_m = trans / n;
  return c;
}

}  // namespace probgrasp::calib::detail
