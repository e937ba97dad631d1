// FrameTracker: KinectFusion-style frame-to-model tracking on a 3-level pyramid, with the
// ICP terms and guards of the pose refinement (icp_terms.hpp, thesis eq 16-17).
//
// Coordinates as in alignToModel: the model is ray cast at the predicted pose T0 (camera
// frame G) at each level's resolution; the estimate is T0 X, X a rigid motion in G.
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "icp_terms.hpp"
#include "probgrasp/core/cpu_time.hpp"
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

/// The window of the tracking cast (RaycastParams::near_image / far_image) at intrinsics k:
/// from the nearest incoming sample that projects within `reach` pixels less `front` to the
/// deepest plus `back` (tiles of reach x reach, each pixel taking its tile and the 8 around
/// it, so at least `reach` pixels in every direction); far = 0 where no sample projects
/// within reach. Samples, not raw depths: they passed the depth-jump test, so a flying
/// pixel does not stretch its neighbours' windows.
struct CastWindow {
  DepthImage near, far;
};
CastWindow castWindow(const std::vector<std::vector<detail::IcpSample>>& samples, const Intrinsics& k, int reach,
                      double front, double back) {
  const int tw = (k.width + reach - 1) / reach, th = (k.height + reach - 1) / reach;
  const float inf = std::numeric_limits<float>::infinity();
  Image<float> lo(tw, th, inf), hi(tw, th, 0.0f);
  for (const auto& level : samples)
    for (const detail::IcpSample& s : level) {
      const int u = static_cast<int>(std::lround(k.fx * s.p.x() / s.p.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * s.p.y() / s.p.z() + k.cy));
      if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
      float &l = lo(u / reach, v / reach), &h = hi(u / reach, v / reach);
      l = std::min(l, s.p.z()), h = std::max(h, s.p.z());
    }
  Image<float> near_t(tw, th, 0.0f), far_t(tw, th, 0.0f);
  for (int ty = 0; ty < th; ++ty)
    for (int tx = 0; tx < tw; ++tx) {
      float l = inf, h = 0;
      for (int y = std::max(ty - 1, 0); y <= std::min(ty + 1, th - 1); ++y)
        for (int x = std::max(tx - 1, 0); x <= std::min(tx + 1, tw - 1); ++x)
          l = std::min(l, lo(x, y)), h = std::max(h, hi(x, y));
      if (!(h > 0)) continue;
      near_t(tx, ty) = static_cast<float>(l - front);
      far_t(tx, ty) = static_cast<float>(h + back);
    }
  CastWindow w{DepthImage(k.width, k.height, 0.0f), DepthImage(k.width, k.height, 0.0f)};
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      w.near(u, v) = near_t(u / reach, v / reach), w.far(u, v) = far_t(u / reach, v / reach);
  return w;
}

/// CPU time of the calling thread [ms] (the per-frame cost on one core, whatever the load).
double threadCpuMs() { return 1e3 * threadCpuSeconds(); }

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
  if (cast_level < 0 || cast_level >= static_cast<int>(iterations.size()))
    throwDataError(source, "track_cast_level", "must name a pyramid level (0 to levels - 1)");
  if (max_coast_frames < 0 || max_coast_frames > 30) throwDataError(source, "track_max_coast_frames", "0 to 30");
  if (cast_reach_px < 1 || cast_reach_px > 64) throwDataError(source, "track_cast_reach_px", "1 to 64 px");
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

  // The incoming frame's pyramid (depth and intrinsics per level).
  const int levels = static_cast<int>(p_.iterations.size());
  std::vector<DepthImage> depth = {frame.depth};
  std::vector<Intrinsics> ks = {k};
  for (int l = 1; l < levels; ++l) depth.push_back(halve(depth.back())), ks.push_back(halve(ks.back()));
  // One cast per frame, at the cast level's resolution (a 5 mm voxel spans ~5 px at 0.5 m
  // in the full image, so the half-resolution cast still samples the model fully); every
  // level's samples are associated with it through its intrinsics. Each ray marches only
  // where its pixel can pair (castWindow): a pair is at most max_distance_m apart, the
  // crossing needs a positive sample up to a truncation in front of the surface and a
  // negative one behind it, and the correction moves a point by a few pixels. Model surface
  // in front of that window (on this noise: blobs of flying pixels in free space) would only
  // make pairs the distance test rejects.
  const auto levelParams = [&](int l) {
    IcpParams ip = p_.icp;
    if (l > 0) ip.pixel_stride = 1;  // coarse levels: every pixel (already 1/4, 1/16 of them)
    return ip;
  };
  std::vector<std::vector<IcpSample>> samples(levels);
  for (int l = 0; l < levels; ++l) samples[l] = incomingSamples(depth[l], ks[l], levelParams(l), zmin_, zmax_);
  const int cl = p_.cast_level;
  const double trunc = model.truncation(), reach_m = p_.icp.max_distance_m;
  const CastWindow window = castWindow(samples, ks[cl], p_.cast_reach_px, reach_m + trunc, reach_m + 2 * trunc);
  RaycastParams rp;
  rp.min_depth_m = zmin_;
  rp.max_depth_m = zmax_;
  rp.skip_free_space = true;
  rp.near_image = &window.near;
  rp.far_image = &window.far;
  const double cast_start = threadCpuMs();
  const RaycastResult cast = raycast(model, ks[cl], predicted, rp);
  rec.cast_cpu_ms = threadCpuMs() - cast_start;

  std::string lost;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int l = levels - 1; l >= 0 && lost.empty(); --l) {
    const IcpParams ip = levelParams(l);
    for (int it = 0; it < p_.iterations[l]; ++it) {
      const IcpPairs pr = associate(samples[l], X.cast<float>(), cast, ks[cl], ip);
      if (l == 0 && it == 0) rec.rms_initial_m = pr.rms_m;
      if (pr.src.size() < static_cast<size_t>(ip.min_inliers)) {
        lost = fmt::format("too few pairs at level {}: {} < {} (model pixels {}, samples {})", l, pr.src.size(),
                           ip.min_inliers, cast.hits, samples[l].size());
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
  }
  if (lost.empty()) {
    const IcpPairs last = associate(samples[0], X.cast<float>(), cast, ks[cl], p_.icp);
    rec.samples = samples[0].size();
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
    if (reported_) {
      // The reported motion continues from the prediction, at which this frame is integrated.
      velocity_ = Transform::Identity();
      last_ = predicted, last_reported_ = reported;
      return finish(true);
    }
    // Without poses: the camera keeps moving while it is lost, so the next frame is predicted
    // by coasting on the last velocity (from this frame's prediction) for up to
    // max_coast_frames lost frames in a row; after that from the last coasted pose at rest.
    if (coasted_ < p_.max_coast_frames) {
      last_ = predicted;
      ++coasted_;
    } else {
      velocity_ = Transform::Identity();
    }
    return finish(false);
  }
  rec.status = "ok";
  rec.tracked = true;
  rec.T_W_C = orthonormalised(Transform(predicted * X));
  velocity_ = orthonormalised(Transform(last_->inverse() * rec.T_W_C));
  last_ = rec.T_W_C, last_reported_ = reported;
  coasted_ = 0;
  return finish(true);
}

}  // namespace probgrasp::fusion
