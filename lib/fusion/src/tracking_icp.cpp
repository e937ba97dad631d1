// FrameTracker: KinectFusion-style frame-to-model tracking on a 3-level pyramid, with the
// ICP terms and guards of the pose refinement (icp_terms.hpp, thesis eq 16-17).
//
// Coordinates as in alignToModel: the model is ray cast at the predicted pose T0 (camera
// frame G) at each level's resolution; the estimate is T0 X, X a rigid motion in G.
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "icp_terms.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/fusion/tracking.hpp"

namespace probgrasp::fusion {
namespace {

/// Half resolution: each 2x2 block -> the mean of its valid depths within 3 % of the
/// block's first valid one (KinectFusion's pyrDown keeps neighbours within 3 sigma of the
/// centre; a depth edge must not average foreground and background).
DepthImage halve(const DepthImage& d) {
  DepthImage out(d.width() / 2, d.height() / 2);
  for (int v = 0; v < out.height(); ++v)
    for (int u = 0; u < out.width(); ++u) {
      float ref = 0, sum = 0;
      int n = 0;
      for (int dv = 0; dv < 2; ++dv)
        for (int du = 0; du < 2; ++du) {
          const float z = d(2 * u + du, 2 * v + dv);
          if (!(z > 0)) continue;
          if (n == 0) ref = z;
          if (std::abs(z - ref) > 0.03f * ref) continue;
          sum += z, ++n;
        }
      out(u, v) = n > 0 ? sum / n : 0.0f;
    }
  return out;
}

/// Intrinsics of the half-resolution image (pixel centres: c' = (c + 0.5) / 2 - 0.5).
Intrinsics halve(const Intrinsics& k) {
  Intrinsics h = k;
  h.width = k.width / 2, h.height = k.height / 2;
  h.fx = k.fx / 2, h.fy = k.fy / 2;
  h.cx = (k.cx + 0.5) / 2 - 0.5, h.cy = (k.cy + 0.5) / 2 - 0.5;
  return h;
}

/// CPU time of the calling thread [ms] (the per-frame cost on one core, whatever the load).
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

Transform orthonormalised(const Transform& t) {
  Transform out = t;
  out.linear() = Eigen::Quaterniond(t.linear()).normalized().toRotationMatrix();
  return out;
}

}  // namespace

Tracking parseTracking(const std::string& name, const std::string& field) {
  if (name == "none") return Tracking::None;
  if (name == "icp") return Tracking::Icp;
  throwUsageError(field, "unknown tracking '" + name + "' (expected none or icp)");
}
std::string trackingName(Tracking t) { return t == Tracking::Icp ? "icp" : "none"; }

IcpParams TrackerParams::defaultIcp() {
  IcpParams p;
  // A hand-held camera at walking speed moves ~2 cm per 30 Hz frame; constant velocity
  // predicts most of it, the rest must fit the pair distance at the coarsest level.
  p.max_distance_m = 0.03;
  // No normal-compatibility test (as Open3D's point-to-plane RGBD odometry: the pair
  // distance alone, the model's normals in the residual). Normals of the incoming frame from
  // +-2 px differences are noise under D435-like pixel noise (sigma 3-7 mm at 0.5 m against
  // a 3.7 mm baseline): against the model's normals their median angle was 68 deg even at the
  // exact pose, and a 30 deg test rejected 94 % of the correct pairs (bench/tracking/RESULTS.md).
  p.max_normal_angle_rad = M_PI;
  p.max_step_m = 0.05;
  p.max_step_rad = 10.0 * M_PI / 180.0;
  p.pixel_stride = 2;
  p.normal_radius_px = 2;
  return p;
}

void TrackerParams::validate(const std::string& source) const {
  if (iterations.empty() || iterations.size() > 5) throwDataError(source, "track_iterations", "1 to 5 levels");
  for (int it : iterations)
    if (it < 1 || it > 50) throwDataError(source, "track_iterations", "each level 1 to 50 steps");
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    throwDataError(source, "track_min_inlier_fraction", "must lie in [0, 1]");
  if (!(max_rms_m > 0)) throwDataError(source, "track_max_rms_m", "must be > 0");
  IcpParams check = icp;
  check.iterations = 1;  // the tracker has its own per-level counts
  check.validate(source);
}

FrameTracker::FrameTracker(TrackerParams p, bool reported_poses, double min_depth_m, double max_depth_m)
    : p_(std::move(p)), reported_(reported_poses), zmin_(min_depth_m), zmax_(max_depth_m) {
  p_.validate("tracking parameters");
}

std::optional<Transform> FrameTracker::track(const TsdfVolume& model, const DepthFrame& frame, const Intrinsics& k) {
  using namespace detail;
  const auto t_start = std::chrono::steady_clock::now();
  const double cpu_start = threadCpuMs();
  TrackedFrame rec;
  rec.frame = frame.index;
  rec.timestamp_s = frame.timestamp_s;
  auto finish = [&](bool integrate) {
    rec.integrated = integrate;
    rec.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
    rec.cpu_ms = threadCpuMs() - cpu_start;
    frames_.push_back(rec);
    return integrate ? std::optional<Transform>(rec.T_W_C) : std::nullopt;
  };
  const Transform reported = reported_ ? frame.T_W_C : Transform::Identity();
  if (!last_) {
    rec.status = "first";
    rec.tracked = true;
    rec.T_W_C = reported;
    last_ = reported, last_reported_ = reported;
    return finish(true);
  }
  const Transform predicted = orthonormalised(reported_ ? Transform(*last_ * last_reported_->inverse() * reported)
                                                        : Transform(*last_ * velocity_));

  // Pyramids of the incoming frame and of the model's ray casts at the prediction.
  const int levels = static_cast<int>(p_.iterations.size());
  std::vector<DepthImage> depth = {frame.depth};
  std::vector<Intrinsics> ks = {k};
  for (int l = 1; l < levels; ++l) depth.push_back(halve(depth.back())), ks.push_back(halve(ks.back()));
  // Rays only need to find the model within reach of the frame's depths (a pair is at most
  // max_distance_m apart; the crossing needs a positive sample in front of it): casting
  // [min - margin, max + margin] instead of the whole depth range saves most of the march.
  float dmin = std::numeric_limits<float>::infinity(), dmax = 0;
  for (const float z : depth[0].pixels())
    if (z >= zmin_ && z <= zmax_) dmin = std::min(dmin, z), dmax = std::max(dmax, z);
  const double margin = p_.icp.max_distance_m + 2 * model.truncation();
  RaycastParams rp;
  rp.min_depth_m = std::max(zmin_, dmin - margin);
  rp.max_depth_m = std::min(zmax_, dmax + margin);
  rp.skip_free_space = true;

  std::string lost;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  std::vector<IcpSample> fine_samples;
  RaycastResult fine_cast;
  for (int l = levels - 1; l >= 0 && lost.empty(); --l) {
    IcpParams ip = p_.icp;
    if (l > 0) ip.pixel_stride = 1;  // coarse levels: every pixel (already 1/4, 1/16 of them)
    RaycastResult cast = raycast(model, ks[l], predicted, rp);
    std::vector<IcpSample> samples = incomingSamples(depth[l], ks[l], ip, zmin_, zmax_);
    for (int it = 0; it < p_.iterations[l]; ++it) {
      const IcpPairs pr = associate(samples, X.cast<float>(), cast, ks[l], ip);
      if (l == 0 && it == 0) rec.rms_initial_m = pr.rms_m;
      if (pr.src.size() < static_cast<size_t>(ip.min_inliers)) {
        lost = fmt::format("too few pairs at level {}: {} < {} (model pixels {}, samples {})", l, pr.src.size(),
                           ip.min_inliers, cast.hits, samples.size());
        break;
      }
      const double cond = conditioning(pr);
      if (!(cond >= kMinConditioning)) {
        lost =
            fmt::format("degenerate geometry at level {}: eigenvalue ratio {:.3g} < {:.0e}", l, cond, kMinConditioning);
        break;
      }
      const Transform step = pointToPlaneStep(pr.src, pr.dst, pr.normals);
      const double step_t = step.translation().norm(), step_r = Eigen::AngleAxisd(step.linear()).angle();
      if (!std::isfinite(step_t) || !std::isfinite(step_r) || step_t > ip.max_step_m || step_r > ip.max_step_rad) {
        lost = fmt::format("implausible step at level {}: {:.3g} m, {:.3g} rad", l, step_t, step_r);
        break;
      }
      X = step * X;
      ++rec.iterations;
      if (step_t < 1e-6 && step_r < 1e-6) break;  // converged
    }
    if (l == 0) fine_samples = std::move(samples), fine_cast = std::move(cast);
  }
  if (lost.empty()) {
    const IcpPairs last = associate(fine_samples, X.cast<float>(), fine_cast, k, p_.icp);
    rec.samples = fine_samples.size();
    rec.inliers = last.src.size();
    rec.rms_m = last.rms_m;
    rec.inlier_fraction = rec.samples ? static_cast<double>(rec.inliers) / rec.samples : 0.0;
    if (rec.inlier_fraction < p_.min_inlier_fraction)
      lost = fmt::format("inlier fraction {:.3f} < {:.3f}", rec.inlier_fraction, p_.min_inlier_fraction);
    else if (rec.rms_m > p_.max_rms_m)
      lost = fmt::format("point-to-plane RMS {:.4f} m > {:.4f} m", rec.rms_m, p_.max_rms_m);
  }
  if (!lost.empty()) {
    rec.status = "lost: " + lost;
    rec.T_W_C = predicted;
    spdlog::warn("tracking, frame {}: {}", frame.index, rec.status);
    // Next frame: from the last tracked pose, no velocity (with poses: the reported motion
    // continues from it, and this frame is integrated at the prediction).
    velocity_ = Transform::Identity();
    if (reported_) {
      last_ = predicted, last_reported_ = reported;
      return finish(true);
    }
    return finish(false);
  }
  rec.status = "ok";
  rec.tracked = true;
  rec.T_W_C = orthonormalised(Transform(predicted * X));
  velocity_ = orthonormalised(Transform(last_->inverse() * rec.T_W_C));
  last_ = rec.T_W_C, last_reported_ = reported;
  return finish(true);
}

}  // namespace probgrasp::fusion
