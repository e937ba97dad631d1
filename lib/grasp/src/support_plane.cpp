// The support plane: given coefficients, or a RANSAC fit of the fused surface
// (support_plane.hpp).
#include "probgrasp/grasp/support_plane.hpp"

#include <cmath>
#include <cstdio>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::grasp {

nlohmann::json SupportPlane::toJson() const {
  return {{"normal", {normal.x(), normal.y(), normal.z()}}, {"offset_m", offset_m}};
}

SupportPlane planeFromCoefficients(const Eigen::Vector4d& abcd, const std::string& field) {
  if (!abcd.allFinite()) throwUsageError(field, "every plane coefficient A,B,C,D must be finite");
  const double n = abcd.head<3>().norm();
  if (!(n > 0)) throwUsageError(field, "the plane normal (A,B,C) must not be zero");
  SupportPlane s;
  s.normal = abcd.head<3>() / n;
  s.offset_m = abcd[3] / n;
  return s;
}

PlaneFit fitSupportPlane(const std::vector<Eigen::Vector3d>& points, const PlaneFitParams& p) {
  if (!(p.distance_threshold_m > 0)) throwUsageError("PlaneFitParams::distance_threshold_m", "must be > 0");
  if (p.max_iterations < 1) throwUsageError("PlaneFitParams::max_iterations", "must be >= 1");
  if (!(p.up.norm() > 0)) throwUsageError("PlaneFitParams::up", "must not be zero");
  PlaneFit out;
  out.points = points.size();
  if (points.size() < 3 || points.size() < p.min_inliers) {
    out.rejected = "too few surface points to fit a plane (" + std::to_string(points.size()) + ")";
    return out;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& x : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())));
  pcl::SACSegmentation<pcl::PointXYZ> seg;  // random = false: PCL's fixed seed, deterministic
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(p.distance_threshold_m);
  seg.setMaxIterations(p.max_iterations);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  seg.segment(inliers, coeff);
  out.inliers = inliers.indices.size();
  if (coeff.values.size() != 4 || inliers.indices.empty()) {
    out.rejected = "RANSAC found no plane";
    return out;
  }
  // PCL's plane: a x + b y + c z + d = 0, i.e. n . x = -d.
  SupportPlane s = planeFromCoefficients(
      Eigen::Vector4d(coeff.values[0], coeff.values[1], coeff.values[2], -static_cast<double>(coeff.values[3])),
      "PlaneFit");
  const Eigen::Vector3d up = p.up.normalized();
  if (s.normal.dot(up) < 0) {
    s.normal = -s.normal;
    s.offset_m = -s.offset_m;
  }
  char buf[200];
  const double tilt = std::acos(std::min(1.0, s.normal.dot(up)));
  if (tilt > p.max_tilt_rad) {
    std::snprintf(buf, sizeof buf, "the largest plane is tilted %.1f deg from up (PlaneFitParams::max_tilt_rad %.1f)",
                  tilt * 180 / M_PI, p.max_tilt_rad * 180 / M_PI);
    out.rejected = buf;
    return out;
  }
  if (out.inliers < p.min_inliers || static_cast<double>(out.inliers) < p.min_inlier_fraction * points.size()) {
    std::snprintf(buf, sizeof buf,
                  "the largest plane holds %zu of %zu surface points (PlaneFitParams::min_inliers, "
                  "min_inlier_fraction)",
                  out.inliers, points.size());
    out.rejected = buf;
    return out;
  }
  out.plane = s;
  return out;
}

PlaneFit fitSupportPlane(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                         const Eigen::AlignedBox3d& target, const PlaneFitParams& p) {
  const std::vector<fusion::SurfacePoint> surface = fusion::extractSurface(vol, fp.variant, fp, {});
  std::vector<Eigen::Vector3d> points;
  points.reserve(surface.size());
  for (const fusion::SurfacePoint& s : surface) {
    const Eigen::Vector3d x = s.position.cast<double>();
    if (!target.contains(x)) points.push_back(x);
  }
  return fitSupportPlane(points, p);
}

}  // namespace probgrasp::grasp
