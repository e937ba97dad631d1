// Hand-eye calibration: PnP per view, cv::calibrateHandEye (thesis 2.2.4, Tsai-Lenz and
// the other closed forms OpenCV offers), joint Ceres refinement on reprojection error.
#include "probgrasp/calib/handeye.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <spdlog/spdlog.h>
#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// M_i with T_C_T_i = X^-1 * M_i * Y (see header).
Transform chainMiddle(const HandEyeObservation& v, HandEyeMode mode) {
  return mode == HandEyeMode::EyeInHand ? Transform(v.T_B_E.inverse()) : v.T_B_E;
}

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

double sumSquaredError(const HandEyeObservation& v, const Transform& T_C_T, const Intrinsics& k) {
  double s = 0;
  for (size_t i = 0; i < v.object_points.size(); ++i)
    s += (project(k, T_C_T * v.object_points[i]) - v.image_points[i]).squaredNorm();
  return s;
}

// Mean of rigid transforms: translations averaged, rotation = SO(3) projection of the
// summed matrices (chordal L2 mean).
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

// Reprojection residual of one model point through the chain X^-1 * M * Y.
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector3d& p, const Eigen::Vector2d& uv, const Transform& m) : p_(p), uv_(uv), m_(m) {}
  template <typename T>
  bool operator()(const T* x, const T* y, const T* k, T* residual) const {
    // x, y: angle-axis (3) + translation (3); k: fx fy cx cy.
    T p[3] = {T(p_.x()), T(p_.y()), T(p_.z())}, q[3], r[3], s[3];
    ceres::AngleAxisRotatePoint(y, p, q);
    for (int i = 0; i < 3; ++i) q[i] += y[3 + i];
    for (int i = 0; i < 3; ++i) {
      r[i] = T(m_.translation()[i]);
      for (int j = 0; j < 3; ++j) r[i] += T(m_.linear()(i, j)) * q[j];
    }
    for (int i = 0; i < 3; ++i) r[i] -= x[3 + i];
    const T inv[3] = {-x[0], -x[1], -x[2]};
    ceres::AngleAxisRotatePoint(inv, r, s);
    residual[0] = k[0] * s[0] / s[2] + k[2] - T(uv_.x());
    residual[1] = k[1] * s[1] / s[2] + k[3] - T(uv_.y());
    return true;
  }
  Eigen::Vector3d p_;
  Eigen::Vector2d uv_;
  Transform m_;
};

void toParams(const Transform& t, double* out) {
  Eigen::AngleAxisd aa(t.linear());
  const Eigen::Vector3d v = aa.axis() * aa.angle();
  for (int i = 0; i < 3; ++i) out[i] = v[i], out[3 + i] = t.translation()[i];
}
Transform fromParams(const double* p) {
  const Eigen::Vector3d v(p[0], p[1], p[2]);
  Transform t = Transform::Identity();
  if (v.norm() > 0) t.linear() = Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return t;
}

nlohmann::json poseJson(const Transform& t) {
  const Eigen::Quaterniond q(t.linear());
  return {{"matrix", probgrasp::toJson(t)},
          {"xyz_m", {t.translation().x(), t.translation().y(), t.translation().z()}},
          {"quat_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

}  // namespace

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
  res.intrinsics = k;
  // Per-view PnP target poses T_C_T_i.
  std::vector<Transform> pnp;
  for (const auto& v : views) pnp.push_back(solveTargetPose(v.image_points, v.object_points, k, v.source));

  // Closed form: cv::calibrateHandEye takes "gripper2base" = M_i^-1 and target2cam = T_C_T_i.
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
  const Transform X_closed = closedForm(params.method, pre);
  Transform X = X_closed;
  // Y from every view, averaged: Y_i = M_i^-1 * X * T_C_T_i.
  std::vector<Transform> ys;
  for (size_t i = 0; i < views.size(); ++i) ys.push_back(chainMiddle(views[i], params.mode).inverse() * X * pnp[i]);
  Transform Y = averageTransforms(ys);
  res.X_initial = X;
  {
    double s = 0;
    size_t n = 0;
    for (size_t i = 0; i < views.size(); ++i) {
      s += sumSquaredError(views[i], X.inverse() * chainMiddle(views[i], params.mode) * Y, k);
      n += views[i].object_points.size();
    }
    res.initial_rms_px = std::sqrt(s / static_cast<double>(n));
  }

  if (params.refine) {
    double x[6], y[6], kk[4] = {k.fx, k.fy, k.cx, k.cy};
    toParams(X, x);
    toParams(Y, y);
    ceres::Problem problem;
    for (const auto& v : views) {
      const Transform m = chainMiddle(v, params.mode);
      for (size_t i = 0; i < v.object_points.size(); ++i)
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 6, 6, 4>(
                                     new ReprojectionCost(v.object_points[i], v.image_points[i], m)),
                                 nullptr, x, y, kk);
    }
    if (!params.refine_intrinsics) problem.SetParameterBlockConstant(kk);
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::DENSE_QR;
    opt.max_num_iterations = params.max_iterations;
    opt.function_tolerance = 1e-14;
    opt.gradient_tolerance = 1e-14;
    opt.parameter_tolerance = 1e-14;
    opt.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(opt, &problem, &summary);
    if (!summary.IsSolutionUsable()) throwDataError("handeye", "refinement", summary.BriefReport());
    spdlog::info("handeye: {}", summary.BriefReport());
    res.ceres_iterations = static_cast<int>(summary.iterations.size());
    X = fromParams(x);
    Y = fromParams(y);
    res.intrinsics.fx = kk[0], res.intrinsics.fy = kk[1], res.intrinsics.cx = kk[2], res.intrinsics.cy = kk[3];
  }
  res.X = X;
  res.Y = Y;

  // Residuals and consistency of PnP poses with the calibrated chain.
  double s_all = 0, pos = 0, rot = 0;
  size_t n_all = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    const Transform chain = X.inverse() * chainMiddle(views[i], params.mode) * Y;
    HandEyeImageResidual r;
    r.source = views[i].source;
    r.n_points = views[i].object_points.size();
    const double s = sumSquaredError(views[i], chain, res.intrinsics);
    r.rms_px = std::sqrt(s / static_cast<double>(r.n_points));
    r.pnp_rms_px = std::sqrt(sumSquaredError(views[i], pnp[i], k) / static_cast<double>(r.n_points));
    r.position_diff_m = translationDistance(pnp[i], chain);
    r.orientation_diff_deg = rotationAngle(pnp[i], chain) * kRadToDeg;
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
  return j;
}

std::string handEyeYaml(const HandEyeResult& r) {
  const bool in_hand = r.params.mode == HandEyeMode::EyeInHand;
  const Eigen::Quaterniond q(r.X.linear());
  const auto& t = r.X.translation();
  std::string s;
  s += in_hand ? "# Camera in flange, T_E_C: p_flange = T_E_C * p_camera (probgrasp handeye)\n"
               : "# Camera in robot base, T_B_C: p_base = T_B_C * p_camera (probgrasp handeye)\n";
  s += fmt::format("parent: {}\nchild: camera\nmode: {}\nmethod: {}\nrms_px: {:.6g}\n", in_hand ? "flange" : "base",
                   toString(r.params.mode), toString(r.params.method), r.rms_px);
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
