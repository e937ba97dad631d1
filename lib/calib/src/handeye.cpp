// Hand-eye calibration: PnP per view, cv::calibrateHandEye (thesis 2.2.4, Tsai-Lenz and
// the other closed forms OpenCV offers), the refinement candidates (handeye_refine.cpp),
// their leave-one-view-out check (handeye_check.cpp) and the choice.
#include "probgrasp/calib/handeye.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <spdlog/spdlog.h>
#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "handeye_fit.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

cv::Mat toCv(const Eigen::Matrix3d& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}
cv::Mat toCv(const Eigen::Vector3d& v) {
  cv::Mat out;
  cv::eigen2cv(v, out);
  return out;
}

Eigen::Vector2d project(const Intrinsics& k, const Eigen::Vector3d& p) {
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

nlohmann::json poseJson(const Transform& t) {
  const Eigen::Quaterniond q(t.linear());
  return {{"matrix", probgrasp::toJson(t)},
          {"xyz_m", {t.translation().x(), t.translation().y(), t.translation().z()}},
          {"quat_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

double chainRms(const std::vector<HandEyeObservation>& views, const detail::HandEyeFit& f, HandEyeMode mode) {
  double s = 0;
  size_t n = 0;
  for (const auto& v : views) {
    s += detail::sumSquaredError(v, f.X.inverse() * detail::chainMiddle(v, mode) * f.Y, f.k);
    n += v.object_points.size();
  }
  return std::sqrt(s / static_cast<double>(n));
}

}  // namespace

namespace detail {

Transform chainMiddle(const HandEyeObservation& v, HandEyeMode mode) {
  return mode == HandEyeMode::EyeInHand ? Transform(v.T_B_E.inverse()) : v.T_B_E;
}

double sumSquaredError(const HandEyeObservation& v, const Transform& T_C_T, const Intrinsics& k) {
  double s = 0;
  for (size_t i = 0; i < v.object_points.size(); ++i)
    s += (project(k, T_C_T * v.object_points[i]) - v.image_points[i]).squaredNorm();
  return s;
}

Transform averageTransforms(const std::vector<Transform>& ts) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const auto& x : ts) sum += x.linear(), t += x.translation();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0 ? 1 : -1;
  Transform out = Transform::Identity();
  out.linear() = svd.matrixU() * d * svd.matrixV().transpose();
  out.translation() = t / static_cast<double>(ts.size());
  return out;
}

std::vector<Transform> pnpPoses(const std::vector<HandEyeObservation>& views, const Intrinsics& k) {
  std::vector<Transform> pnp;
  for (const auto& v : views) pnp.push_back(solveTargetPose(v.image_points, v.object_points, k, v.source));
  return pnp;
}

HandEyeFit fitClosedForm(const std::vector<HandEyeObservation>& views, const Intrinsics& k,
                         const HandEyeParams& params) {
  const std::vector<Transform> pnp = pnpPoses(views, k);
  // cv::calibrateHandEye takes "gripper2base" = M_i^-1 and target2cam = T_C_T_i.
  std::vector<cv::Mat> R_g, t_g;
  for (const auto& v : views) {
    const Transform g = chainMiddle(v, params.mode).inverse();
    R_g.push_back(toCv(Eigen::Matrix3d(g.linear())));
    t_g.push_back(toCv(Eigen::Vector3d(g.translation())));
  }
  // Solves A_i X' B'_i = const with B'_i = pre * T_C_T_i, so X = X' * pre.
  auto closedForm = [&](HandEyeMethod m, const Transform& pre) {
    std::vector<cv::Mat> R_t, t_t;
    for (const auto& t : pnp) {
      const Transform b = pre * t;
      R_t.push_back(toCv(Eigen::Matrix3d(b.linear())));
      t_t.push_back(toCv(Eigen::Vector3d(b.translation())));
    }
    const cv::HandEyeCalibrationMethod cv_method[] = {cv::CALIB_HAND_EYE_TSAI, cv::CALIB_HAND_EYE_PARK,
                                                      cv::CALIB_HAND_EYE_HORAUD, cv::CALIB_HAND_EYE_ANDREFF,
                                                      cv::CALIB_HAND_EYE_DANIILIDIS};
    cv::Mat R_x, t_x;
    try {
      cv::calibrateHandEye(R_g, t_g, R_t, t_t, R_x, t_x, cv_method[static_cast<int>(m)]);
    } catch (const cv::Exception& e) {
      throwDataError("handeye", toString(m), std::string("cv::calibrateHandEye failed: ") + e.what());
    }
    Eigen::Matrix3d Rx;
    Eigen::Vector3d tx;
    cv::cv2eigen(R_x, Rx);
    cv::cv2eigen(t_x, tx);
    if (!Rx.allFinite() || !tx.allFinite() || std::abs(Rx.determinant() - 1) > 1e-3)
      throwDataError("handeye", "robot poses", "closed-form hand-eye failed (degenerate motions?)");
    return Transform(makeRigidTransform(Rx, tx, "handeye", "closed-form X", 1e-3) * pre);
  };
  // Tsai-Lenz (and OpenCV's Horaud / Daniilidis) lose accuracy when X rotates by close to
  // 180 deg (Tsai's Rodrigues-type parameter tan(theta/2) diverges; common for eye-to-hand
  // cameras looking down). Precondition: rotate the camera frame by Park's rotation, solve
  // for X' ~ I with the chosen method, and map back exactly.
  Transform pre = Transform::Identity();
  if (params.method != HandEyeMethod::Park) pre.linear() = closedForm(HandEyeMethod::Park, pre).linear();
  HandEyeFit f;
  f.k = k;
  f.X = closedForm(params.method, pre);
  // Y from every view, averaged: Y_i = M_i^-1 * X * T_C_T_i.
  std::vector<Transform> ys;
  for (size_t i = 0; i < views.size(); ++i) ys.push_back(chainMiddle(views[i], params.mode).inverse() * f.X * pnp[i]);
  f.Y = averageTransforms(ys);
  return f;
}

}  // namespace detail

HandEyeMethod parseHandEyeMethod(const std::string& name) {
  if (name == "tsai") return HandEyeMethod::Tsai;
  if (name == "park") return HandEyeMethod::Park;
  if (name == "horaud") return HandEyeMethod::Horaud;
  if (name == "andreff") return HandEyeMethod::Andreff;
  if (name == "daniilidis") return HandEyeMethod::Daniilidis;
  throwUsageError("HandEyeParams::method", "'" + name + "': expected tsai|park|horaud|andreff|daniilidis");
}
std::string toString(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::Tsai:
      return "tsai";
    case HandEyeMethod::Park:
      return "park";
    case HandEyeMethod::Horaud:
      return "horaud";
    case HandEyeMethod::Andreff:
      return "andreff";
    case HandEyeMethod::Daniilidis:
      return "daniilidis";
  }
  return "?";
}
HandEyeMode parseHandEyeMode(const std::string& name) {
  if (name == "eye-in-hand") return HandEyeMode::EyeInHand;
  if (name == "eye-to-hand") return HandEyeMode::EyeToHand;
  throwUsageError("HandEyeParams::mode", "'" + name + "': expected eye-in-hand|eye-to-hand");
}
std::string toString(HandEyeMode m) { return m == HandEyeMode::EyeInHand ? "eye-in-hand" : "eye-to-hand"; }
HandEyeChoice parseHandEyeChoice(const std::string& name) {
  if (name == "auto") return HandEyeChoice::Auto;
  if (name == "closed-form") return HandEyeChoice::ClosedForm;
  if (name == "refined") return HandEyeChoice::Refined;
  throwUsageError("HandEyeParams::choice", "'" + name + "': expected auto|closed-form|refined");
}
std::string toString(HandEyeChoice c) {
  return c == HandEyeChoice::Auto ? "auto" : c == HandEyeChoice::ClosedForm ? "closed-form" : "refined";
}

Transform solveTargetPose(const std::vector<Eigen::Vector2d>& image_points,
                          const std::vector<Eigen::Vector3d>& object_points, const Intrinsics& k,
                          const std::string& source) {
  if (image_points.size() != object_points.size() || image_points.size() < 4)
    throwDataError(source, "target", "PnP needs at least 4 matched points");
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t i = 0; i < image_points.size(); ++i) {
    obj.emplace_back(object_points[i].x(), object_points[i].y(), object_points[i].z());
    img.emplace_back(image_points[i].x(), image_points[i].y());
  }
  cv::Mat K = toCv(k.K());
  cv::Mat rvec, tvec;
  const bool planar = std::all_of(object_points.begin(), object_points.end(),
                                  [](const Eigen::Vector3d& p) { return std::abs(p.z()) < 1e-12; });
  bool ok =
      cv::solvePnP(obj, img, K, cv::noArray(), rvec, tvec, false, planar ? cv::SOLVEPNP_IPPE : cv::SOLVEPNP_ITERATIVE);
  if (ok) ok = cv::solvePnP(obj, img, K, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  if (!ok) throwDataError(source, "target", "PnP failed");
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  if (te.z() <= 0) throwDataError(source, "target", "PnP put the target behind the camera");
  return makeRigidTransform(Re, te, source, "PnP pose", 1e-6);
}

double rotationAxisSpread(const std::vector<Transform>& T_B_E, HandEyeMode mode) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < T_B_E.size(); ++i) {
    const Transform Mi = mode == HandEyeMode::EyeInHand ? Transform(T_B_E[i].inverse()) : T_B_E[i];
    for (size_t j = i + 1; j < T_B_E.size(); ++j) {
      const Transform Mj = mode == HandEyeMode::EyeInHand ? Transform(T_B_E[j].inverse()) : T_B_E[j];
      const Eigen::AngleAxisd aa(Eigen::Matrix3d(Mi.linear() * Mj.linear().transpose()));
      const Eigen::Vector3d r = aa.angle() * aa.axis();
      scatter += r * r.transpose();
    }
  }
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();  // ascending
  if (!(lambda[2] > 0)) return 0.0;
  return std::sqrt(std::max(lambda[1], 0.0) / lambda[2]);
}

HandEyeResult calibrateHandEye(const std::vector<HandEyeObservation>& views, const Intrinsics& k,
                               const HandEyeParams& params) {
  if (views.size() < std::max<size_t>(params.min_images, 3))
    throwDataError(
        "handeye", "views",
        fmt::format("{} usable views, at least {} needed", views.size(), std::max<size_t>(params.min_images, 3)));
  {
    std::vector<Transform> poses;
    for (const auto& v : views) poses.push_back(v.T_B_E);
    const double spread = rotationAxisSpread(poses, params.mode);
    if (!(spread >= params.min_rotation_axis_spread))
      throwDataError(
          "handeye", "T_B_E",
          fmt::format("degenerate robot motion: the relative rotations share one axis (axis spread {:.3g} < "
                      "min_rotation_axis_spread {:.3g}); rotate the flange about at least two clearly different axes",
                      spread, params.min_rotation_axis_spread));
  }
  HandEyeResult res;
  res.params = params;
  const std::vector<Transform> pnp = detail::pnpPoses(views, k);
  const detail::HandEyeFit closed = detail::fitClosedForm(views, k, params);
  res.X_initial = closed.X;
  res.initial_rms_px = chainRms(views, closed, params.mode);

  // Image noise for the residual weights: given, or the pooled PnP residual per coordinate
  // (PnP fits 6 parameters per view, so it slightly underestimates; the floor keeps a
  // noise-free set finite).
  res.pixel_sigma_px = params.pixel_sigma_px;
  if (!(res.pixel_sigma_px > 0)) {
    double s = 0;
    size_t n = 0;
    for (size_t i = 0; i < views.size(); ++i)
      s += detail::sumSquaredError(views[i], pnp[i], k), n += views[i].object_points.size();
    res.pixel_sigma_px = std::max(std::sqrt(s / (2.0 * static_cast<double>(n))), 0.05);
  }
  const double sigma_px = res.pixel_sigma_px;

  auto candidate = [&](const std::string& name, const detail::HandEyeFit& f, const detail::HandEyeFitter& fitter) {
    HandEyeCandidate c;
    c.name = name;
    c.X = f.X, c.Y = f.Y, c.intrinsics = f.k;
    c.rms_px = chainRms(views, f, params.mode);
    c.ceres_iterations = f.iterations;
    c.intrinsics_rel_sigma = f.intrinsics_rel_sigma;
    double st = 0, sr = 0;
    for (const auto& d : f.robot_corrections)
      st += d.translation().squaredNorm(), sr += std::pow(Eigen::AngleAxisd(d.linear()).angle(), 2);
    if (!f.robot_corrections.empty()) {
      c.robot_correction_rms_m = std::sqrt(st / f.robot_corrections.size());
      c.robot_correction_rms_rad = std::sqrt(sr / f.robot_corrections.size());
    }
    c.check = detail::checkSolution(views, f, fitter, params.mode);
    return c;
  };
  const detail::HandEyeFitter closed_fitter = [&](const std::vector<HandEyeObservation>& vs) {
    return detail::fitClosedForm(vs, k, params);
  };
  res.candidates.push_back(candidate("closed_form", closed, closed_fitter));
  if (params.refine) {
    // Each fold of the leave-one-view-out check refits from its own closed form.
    auto refined_fitter = [&](const HandEyeParams& pp, bool with_k) {
      return detail::HandEyeFitter([&, pp, with_k](const std::vector<HandEyeObservation>& vs) {
        // As the full solve: the intrinsics start from the refinement with K fixed.
        const detail::HandEyeFit start =
            detail::fitRefined(vs, detail::fitClosedForm(vs, k, params), pp, sigma_px, false);
        return with_k ? detail::fitRefined(vs, start, pp, sigma_px, true) : start;
      });
    };
    // Two models of the robot: its poses exact (errors land in X, Y: what a kinematic
    // calibration error does), or each pose uncertain with the repeatability prior (what
    // random pose noise does). The leave-one-view-out check decides between them.
    HandEyeParams exact = params;
    exact.robot_position_sigma_m = exact.robot_rotation_sigma_rad = 0;
    const detail::HandEyeFit refined = detail::fitRefined(views, closed, exact, sigma_px, false);
    spdlog::info("handeye: refined in {} iterations", refined.iterations);
    res.candidates.push_back(candidate("refined", refined, refined_fitter(exact, false)));
    if (params.robot_position_sigma_m > 0 && params.robot_rotation_sigma_rad > 0) {
      const detail::HandEyeFit uncertain = detail::fitRefined(views, closed, params, sigma_px, false);
      res.candidates.push_back(candidate("refined_uncertain_robot", uncertain, refined_fitter(params, false)));
    }
    if (params.refine_intrinsics) {
      // Eight views of a planar target cannot separate the focal length from the target
      // distance and the robot's errors: fx moved 607.6 -> 656.6 px on a real set (issue 18).
      if (views.size() < params.min_views_for_intrinsics) {
        res.intrinsics_refused = fmt::format(
            "{} views < min_views_for_intrinsics {}: too few to separate fx, fy from the target distance and the "
            "robot's pose errors",
            views.size(), params.min_views_for_intrinsics);
      } else {
        // With the robot poses exact: per-view corrections and K together are too free.
        const detail::HandEyeFit with_k = detail::fitRefined(views, refined, exact, sigma_px, true);
        if (!(with_k.intrinsics_rel_sigma <= params.max_intrinsics_rel_sigma))
          res.intrinsics_refused = fmt::format(
              "fx, fy are poorly determined by these views: relative 1-sigma {:.3g} > "
              "max_intrinsics_rel_sigma {:.3g}",
              with_k.intrinsics_rel_sigma, params.max_intrinsics_rel_sigma);
        else
          res.candidates.push_back(candidate("refined_intrinsics", with_k, refined_fitter(exact, true)));
      }
      if (!res.intrinsics_refused.empty())
        spdlog::warn("handeye: intrinsics refinement refused: {}", res.intrinsics_refused);
    }
  }

  // The choice: a refinement must predict held-out views better than the closed form.
  size_t pick = 0;
  if (params.choice == HandEyeChoice::ClosedForm || res.candidates.size() == 1) {
    res.choice_reason = res.candidates.size() == 1 ? "no refinement" : "choice closed-form";
  } else if (params.choice == HandEyeChoice::Refined) {
    pick = res.candidates.size() - 1;
    res.choice_reason = "choice refined";
  } else if (res.candidates[0].check.n_views == 0) {
    res.choice_reason = "fewer than 4 views: no leave-one-view-out check, the closed form is kept";
  } else {
    // Paired per-view comparison with the closed form: mean improvement, its standard error.
    auto improvement = [&](const HandEyeCheck& a, const HandEyeCheck& b) {
      const size_t n = a.lovo_view_rms_px.size();
      double m = 0, v = 0;
      for (size_t j = 0; j < n; ++j) m += a.lovo_view_rms_px[j] - b.lovo_view_rms_px[j];
      m /= n;
      for (size_t j = 0; j < n; ++j) v += std::pow(a.lovo_view_rms_px[j] - b.lovo_view_rms_px[j] - m, 2);
      return std::pair{m, std::sqrt(v / (n - 1) / n)};
    };
    const HandEyeCheck& base = res.candidates[0].check;
    std::string why = "no refinement improves it significantly";
    for (size_t i = 1; i < res.candidates.size(); ++i) {
      const HandEyeCheck& c = res.candidates[i].check;
      if (c.n_views == 0) continue;
      const auto [gain, se] = improvement(base, c);
      const bool better = gain >= params.min_lovo_improvement * base.lovo_rms_px && gain > 2 * se &&
                          c.lovo_rms_px < res.candidates[pick].check.lovo_rms_px;
      res.candidates[i].lovo_gain_px = gain;
      res.candidates[i].lovo_gain_se_px = se;
      if (better)
        pick = i, why = fmt::format("{} improves it by {:.3g} +- {:.2g} px", res.candidates[i].name, gain, se);
    }
    res.choice_reason = fmt::format(
        "leave-one-view-out reprojection RMS: closed form {:.4g} px, {} (needs >= {:g} % "
        "and > 2 standard errors)",
        base.lovo_rms_px, why, 100 * params.min_lovo_improvement);
  }
  const HandEyeCandidate& chosen = res.candidates[pick];
  res.chosen = chosen.name;
  res.ceres_iterations = chosen.ceres_iterations;
  res.intrinsics = chosen.intrinsics;
  const Transform X = chosen.X, Y = chosen.Y;
  res.X = X;
  res.Y = Y;

  // Residuals and consistency of PnP poses (with the chosen intrinsics) with the chain.
  const std::vector<Transform> pnp_chosen =
      pick > 0 && chosen.name == "refined_intrinsics" ? detail::pnpPoses(views, res.intrinsics) : pnp;
  double s_all = 0, pos = 0, rot = 0;
  size_t n_all = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    const Transform chain = X.inverse() * detail::chainMiddle(views[i], params.mode) * Y;
    HandEyeImageResidual r;
    r.source = views[i].source;
    r.n_points = views[i].object_points.size();
    const double s = detail::sumSquaredError(views[i], chain, res.intrinsics);
    r.rms_px = std::sqrt(s / static_cast<double>(r.n_points));
    r.pnp_rms_px =
        std::sqrt(detail::sumSquaredError(views[i], pnp_chosen[i], res.intrinsics) / static_cast<double>(r.n_points));
    r.position_diff_m = translationDistance(pnp_chosen[i], chain);
    r.orientation_diff_deg = rotationAngle(pnp_chosen[i], chain) * kRadToDeg;
    s_all += s;
    n_all += r.n_points;
    pos += r.position_diff_m;
    rot += r.orientation_diff_deg;
    res.images.push_back(r);
  }
  res.rms_px = std::sqrt(s_all / static_cast<double>(n_all));
  res.sqrt_cost_per_residual_px = std::sqrt(0.5 * s_all / (2.0 * static_cast<double>(n_all)));
  res.mean_position_diff_m = pos / static_cast<double>(views.size());
  res.mean_orientation_diff_deg = rot / static_cast<double>(views.size());
  return res;
}

nlohmann::json toJson(const HandEyeResult& r) {
  const bool in_hand = r.params.mode == HandEyeMode::EyeInHand;
  nlohmann::json j;
  j["method"] = toString(r.params.method);
  j["mode"] = toString(r.params.mode);
  j["refined"] = r.params.refine;
  j["refine_intrinsics"] = r.params.refine_intrinsics;
  j["n_images"] = r.images.size();
  j["rms_px"] = r.rms_px;
  j["rms_per_coordinate_px"] = r.rms_px / std::sqrt(2.0);
  j["sqrt_cost_per_residual_px"] = r.sqrt_cost_per_residual_px;
  j["initial_rms_px"] = r.initial_rms_px;
  j["mean_position_diff_m"] = r.mean_position_diff_m;
  j["mean_orientation_diff_deg"] = r.mean_orientation_diff_deg;
  j["ceres_iterations"] = r.ceres_iterations;
  j[in_hand ? "T_E_C" : "T_B_C"] = poseJson(r.X);
  j[in_hand ? "T_E_C_initial" : "T_B_C_initial"] = poseJson(r.X_initial);
  j[in_hand ? "T_B_T" : "T_E_T"] = poseJson(r.Y);
  j["intrinsics"] = {
      {"fx", r.intrinsics.fx}, {"fy", r.intrinsics.fy}, {"cx", r.intrinsics.cx}, {"cy", r.intrinsics.cy}};
  auto& imgs = j["images"] = nlohmann::json::array();
  for (const auto& i : r.images)
    imgs.push_back({{"image", i.source},
                    {"n_points", i.n_points},
                    {"rms_px", i.rms_px},
                    {"pnp_rms_px", i.pnp_rms_px},
                    {"position_diff_m", i.position_diff_m},
                    {"orientation_diff_deg", i.orientation_diff_deg}});
  // Every solution side by side with its ground-truth-free check (issue 18).
  j["chosen"] = r.chosen;
  j["choice"] = toString(r.params.choice);
  j["choice_reason"] = r.choice_reason;
  j["pixel_sigma_px"] = r.pixel_sigma_px;
  j["robot_position_sigma_m"] = r.params.robot_position_sigma_m;
  j["robot_rotation_sigma_rad"] = r.params.robot_rotation_sigma_rad;
  if (!r.intrinsics_refused.empty()) j["intrinsics_refused"] = r.intrinsics_refused;
  auto& cands = j["candidates"] = nlohmann::json::object();
  for (const auto& c : r.candidates) {
    nlohmann::json cj = {
        {"X", poseJson(c.X)},
        {"Y", poseJson(c.Y)},
        {"intrinsics",
         {{"fx", c.intrinsics.fx}, {"fy", c.intrinsics.fy}, {"cx", c.intrinsics.cx}, {"cy", c.intrinsics.cy}}},
        {"rms_px", c.rms_px},
        {"ceres_iterations", c.ceres_iterations},
        {"robot_correction_rms_m", c.robot_correction_rms_m},
        {"robot_correction_rms_rad", c.robot_correction_rms_rad},
        {"target_pose_spread",
         {{"rotation_deg", c.check.spread_rotation_deg}, {"translation_m", c.check.spread_translation_m}}},
        {"X_change_from_closed_form",
         {{"translation_m", translationDistance(c.X, r.X_initial)},
          {"rotation_deg", rotationAngle(c.X, r.X_initial) * kRadToDeg}}}};
    if (c.name == "refined_intrinsics") cj["intrinsics_rel_sigma"] = c.intrinsics_rel_sigma;
    if (c.name != "closed_form")
      cj["lovo_gain_over_closed_form_px"] = {{"mean", c.lovo_gain_px}, {"standard_error", c.lovo_gain_se_px}};
    if (c.check.n_views > 0)
      cj["leave_one_view_out"] = {{"views", c.check.n_views},
                                  {"rms_px", c.check.lovo_rms_px},
                                  {"median_rms_px", c.check.lovo_median_rms_px},
                                  {"rotation_deg", c.check.lovo_rotation_deg},
                                  {"translation_m", c.check.lovo_translation_m},
                                  {"per_view_rms_px", c.check.lovo_view_rms_px}};
    else
      cj["leave_one_view_out"] = nullptr;
    cands[c.name] = cj;
  }
  return j;
}

std::string handEyeYaml(const HandEyeResult& r) {
  const bool in_hand = r.params.mode == HandEyeMode::EyeInHand;
  const Eigen::Quaterniond q(r.X.linear());
  const auto& t = r.X.translation();
  std::string s;
  s += in_hand ? "# Camera in flange, T_E_C: p_flange = T_E_C * p_camera (probgrasp handeye)\n"
               : "# Camera in robot base, T_B_C: p_base = T_B_C * p_camera (probgrasp handeye)\n";
  s += fmt::format("parent: {}\nchild: camera\nmode: {}\nmethod: {}\nsolution: {}\nrms_px: {:.6g}\n",
                   in_hand ? "flange" : "base", toString(r.params.mode), toString(r.params.method),
                   r.chosen.empty() ? "closed_form" : r.chosen, r.rms_px);
  s += fmt::format("x: {:.17g}\ny: {:.17g}\nz: {:.17g}\n", t.x(), t.y(), t.z());
  s += fmt::format("qx: {:.17g}\nqy: {:.17g}\nqz: {:.17g}\nqw: {:.17g}\n", q.x(), q.y(), q.z(), q.w());
  // The robot configs' named-frame form (configs/robots/*.yaml `frames:`): R = Rz Ry Rx.
  const Eigen::Matrix3d& R = r.X.linear();
  const Eigen::Vector3d ypr(std::atan2(R(1, 0), R(0, 0)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                            std::atan2(R(2, 1), R(2, 2)));
  s += fmt::format("camera: {{parent: {}, xyz_m: [{:.17g}, {:.17g}, {:.17g}], rpy_rad: [{:.17g}, {:.17g}, {:.17g}]}}\n",
                   in_hand ? "flange" : "base", t.x(), t.y(), t.z(), ypr[2], ypr[1], ypr[0]);
  s += "matrix:\n";
  const Eigen::Matrix4d m = r.X.matrix();
  for (int i = 0; i < 4; ++i)
    s += fmt::format("  - [{:.17g}, {:.17g}, {:.17g}, {:.17g}]\n", m(i, 0), m(i, 1), m(i, 2), m(i, 3));
  return s;
}

}  // namespace probgrasp::calib
