// alignToModel: one frame's frame-to-model point-to-plane ICP (thesis eq 16-17).
//
// Coordinates: the model is ray cast once per frame from the initial pose T0 (camera
// frame G). The estimate is T = T0 X with X a rigid motion in G; an incoming point p
// (camera frame of the frame) is X p in G. Working in the camera frame keeps the lever
// arms of the small-angle linearisation at the scene depth (about 0.5 m) instead of the
// distance to the world origin.
#include <cmath>

#include <fmt/format.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>
#include <Eigen/Eigenvalues>

#include "icp_terms.hpp"
#include "probgrasp/fusion/pose_refinement.hpp"
#include "probgrasp/fusion/raycast.hpp"

namespace probgrasp::fusion {
namespace {

Eigen::Vector3f backProject(const Intrinsics& k, int u, int v, float z) {
  return {static_cast<float>((u - k.cx) * z / k.fx), static_cast<float>((v - k.cy) * z / k.fy), z};
}

}  // namespace

namespace detail {

std::vector<IcpSample> incomingSamples(const DepthImage& depth, const Intrinsics& k, const IcpParams& p, double zmin,
                                       double zmax) {
  std::vector<IcpSample> out;
  const int r = p.normal_radius_px, s = p.pixel_stride;
  auto valid = [&](int u, int v) {
    const float z = depth(u, v);
    return z >= zmin && z <= zmax;
  };
  for (int v = r; v < depth.height() - r; v += s)
    for (int u = r; u < depth.width() - r; u += s) {
      if (!valid(u, v) || !valid(u - r, v) || !valid(u + r, v) || !valid(u, v - r) || !valid(u, v + r)) continue;
      const float z = depth(u, v);
      const float jump = 0.05f * z;
      if (std::abs(depth(u - r, v) - z) > jump || std::abs(depth(u + r, v) - z) > jump ||
          std::abs(depth(u, v - r) - z) > jump || std::abs(depth(u, v + r) - z) > jump)
        continue;
      const Eigen::Vector3f dx = backProject(k, u + r, v, depth(u + r, v)) - backProject(k, u - r, v, depth(u - r, v));
      const Eigen::Vector3f dy = backProject(k, u, v + r, depth(u, v + r)) - backProject(k, u, v - r, depth(u, v - r));
      Eigen::Vector3f n = dx.cross(dy);
      if (!(n.norm() > 0)) continue;
      n.normalize();
      const Eigen::Vector3f pt = backProject(k, u, v, z);
      if (n.dot(pt) > 0) n = -n;
      out.push_back({pt, n});
    }
  return out;
}

IcpPairs associate(const std::vector<IcpSample>& samples, const Eigen::Isometry3f& X, const RaycastResult& model,
                   const Intrinsics& k, const IcpParams& p) {
  IcpPairs out;
  const float cos_max = static_cast<float>(std::cos(p.max_normal_angle_rad));
  const float d2_max = static_cast<float>(p.max_distance_m * p.max_distance_m);
  double sum = 0;
  for (const IcpSample& s : samples) {
    const Eigen::Vector3f q = X * s.p;
    if (!(q.z() > 0)) continue;
    const int u = static_cast<int>(std::lround(k.fx * q.x() / q.z() + k.cx));
    const int v = static_cast<int>(std::lround(k.fy * q.y() / q.z() + k.cy));
    if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
    const float zg = model.depth(u, v);
    if (!(zg > 0)) continue;
    const Eigen::Vector3f& ng = model.normals(u, v);
    if (!(ng.squaredNorm() > 0.5f)) continue;
    const Eigen::Vector3f pg = backProject(k, u, v, zg);
    if ((q - pg).squaredNorm() > d2_max) continue;
    if ((X.linear() * s.n).dot(ng) < cos_max) continue;
    const double e = (q - pg).dot(ng);
    sum += e * e;
    out.src.push_back(q);
    out.dst.push_back(pg);
    out.normals.push_back(ng);
  }
  out.rms_m = out.src.empty() ? 0.0 : std::sqrt(sum / out.src.size());
  return out;
}

double conditioning(const IcpPairs& pr) {
  double lever = 0;
  for (const auto& p : pr.src) lever += p.cast<double>().squaredNorm();
  lever = std::sqrt(lever / std::max<size_t>(pr.src.size(), 1));
  if (!(lever > 0)) return 0.0;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  for (size_t i = 0; i < pr.src.size(); ++i) {
    Eigen::Matrix<double, 6, 1> row;
    row.head<3>() = pr.src[i].cast<double>().cross(pr.normals[i].cast<double>()) / lever;
    row.tail<3>() = pr.normals[i].cast<double>();
    ata.noalias() += row * row.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(ata, Eigen::EigenvaluesOnly);
  const auto ev = es.eigenvalues();
  return ev(5) > 0 ? ev(0) / ev(5) : 0.0;
}

}  // namespace detail

Transform pointToPlaneStep(const std::vector<Eigen::Vector3f>& src, const std::vector<Eigen::Vector3f>& dst,
                           const std::vector<Eigen::Vector3f>& dst_normals) {
  pcl::PointCloud<pcl::PointNormal> s, d;
  s.resize(src.size());
  d.resize(src.size());
  for (size_t i = 0; i < src.size(); ++i) {
    s[i].getVector3fMap() = src[i];
    d[i].getVector3fMap() = dst[i];
    d[i].getNormalVector3fMap() = dst_normals[i];
  }
  // Builds A^T A and A^T b of eq 17 (x = alpha, beta, gamma, tx, ty, tz) in double and
  // solves the normal equations; the angles are then turned into an exact rotation.
  pcl::registration::TransformationEstimationPointToPlaneLLS<pcl::PointNormal, pcl::PointNormal, double> est;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  est.estimateRigidTransformation(s, d, m);
  Transform T = Transform::Identity();
  T.matrix() = m;
  return T;
}

IcpResult alignToModel(const TsdfVolume& model, const DepthImage& depth, const Intrinsics& k,
                       const Transform& T_W_C_init, const IcpParams& p, double min_depth_m, double max_depth_m) {
  IcpResult r;
  r.T_W_C = T_W_C_init;
  RaycastParams rp;
  rp.min_depth_m = min_depth_m;
  rp.max_depth_m = max_depth_m;
  const RaycastResult cast = raycast(model, k, T_W_C_init, rp);
  r.model_pixels = cast.hits;
  using namespace detail;
  const std::vector<IcpSample> samples = incomingSamples(depth, k, p, min_depth_m, max_depth_m);
  const auto fail = [&](std::string why) {
    r.applied = false;
    r.T_W_C = T_W_C_init;
    r.status = std::move(why);
    return r;
  };

  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int it = 0; it < p.iterations; ++it) {
    const IcpPairs pr = associate(samples, X.cast<float>(), cast, k, p);
    if (it == 0) r.rms_initial_m = pr.rms_m;
    r.inliers = pr.src.size();
    if (pr.src.size() < static_cast<size_t>(p.min_inliers))
      return fail(fmt::format("too few inliers: {} < {} (model pixels {}, incoming samples {})", pr.src.size(),
                              p.min_inliers, cast.hits, samples.size()));
    const double cond = conditioning(pr);
    if (!(cond >= kMinConditioning))
      return fail(
          fmt::format("degenerate geometry: eigenvalue ratio of A^T A {:.3g} < {:.0e}", cond, kMinConditioning));
    const Transform step = pointToPlaneStep(pr.src, pr.dst, pr.normals);
    const double step_t = step.translation().norm();
    const double step_r = Eigen::AngleAxisd(step.linear()).angle();
    if (!std::isfinite(step_t) || !std::isfinite(step_r) || step_t > p.max_step_m || step_r > p.max_step_rad)
      return fail(fmt::format("implausible step: {:.3g} m, {:.3g} rad (limits {} m, {} rad)", step_t, step_r,
                              p.max_step_m, p.max_step_rad));
    X = step * X;
    r.iterations = it + 1;
  }
  const IcpPairs last = associate(samples, X.cast<float>(), cast, k, p);
  r.inliers = last.src.size();
  r.rms_m = last.rms_m;
  r.T_W_C = T_W_C_init * X;
  r.applied = true;
  r.status = "ok";
  return r;
}

}  // namespace probgrasp::fusion
