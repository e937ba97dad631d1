#pragma once
// Frame-to-model camera tracking for recordings without poses (KinectFusion, Newcombe et
// al. 2011; issue 18): each frame is aligned with a ray cast of the volume fused so far,
// from the predicted pose, by projective point-to-plane ICP (thesis eq 16-17, the terms
// and guards of the pose refinement) on a 3-level image pyramid, coarse to fine.
//
// Prediction: without poses, constant velocity (the last motion applied again); with
// poses, the reported relative motion applied to the last tracked pose (so tracking
// refines the reported trajectory). Lost tracking: a guard fails (too few pairs,
// degenerate geometry, implausible step) or, after the finest level, the inlier fraction
// (accepted pairs / finest-level samples) is below min_inlier_fraction or the
// point-to-plane RMS above max_rms_m. A lost frame is not integrated (without poses; with
// poses it is integrated at the prediction, the reported motion). Without poses the next
// frame is predicted by coasting: the last velocity applied from the lost frame's
// prediction, for up to max_coast_frames lost frames in a row, then at rest from the last
// coasted pose. There is no relocalisation: a camera that moves far while lost stays lost.
//
// Cost: one ray cast per frame at the cast level's resolution (half by default), marched
// only where and as deep as the incoming samples can pair (RaycastParams::near_image /
// far_image); every pyramid level pairs with that cast.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/pose_refinement.hpp"
#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::fusion {

enum class Tracking { None, Icp };
/// "none" | "icp"; UsageError naming `field` otherwise.
Tracking parseTracking(const std::string& name, const std::string& field = "--track");
std::string trackingName(Tracking t);

struct TrackerParams {
  /// ICP steps per pyramid level, finest first (level l has 1/2^l of the resolution) [1].
  std::vector<int> iterations = {4, 4, 6};
  /// Association and guards (IcpParams; iterations unused): the finest level's pixel
  /// stride, the pair distance / normal angle tests, min_inliers, the step limits.
  IcpParams icp = defaultIcp();
  double min_inlier_fraction = 0.3;  ///< accepted pairs / finest samples below: lost [1]
  double max_rms_m = 0.01;           ///< finest-level point-to-plane RMS above: lost [m]
  /// The pyramid level whose resolution the model is ray cast at, once per frame; every
  /// level pairs with that cast [level, 0 = full resolution].
  int cast_level = 1;
  /// Lost frames in a row predicted by coasting on the last velocity (no poses) [frames].
  int max_coast_frames = 3;
  /// Pixels cast: those within this many pixels (at the cast level) of a valid depth [px].
  int cast_reach_px = 8;
  void validate(const std::string& source) const;
  static IcpParams defaultIcp();
};

/// One frame's tracking record (the per-frame residual report).
struct TrackedFrame {
  int frame = 0;
  double timestamp_s = 0;
  std::string status;    ///< "first" | "ok" | "lost: <why>"
  bool tracked = false;  ///< first or ok
  bool integrated = false;
  size_t samples = 0, inliers = 0;  ///< finest level
  double inlier_fraction = 0;
  double rms_initial_m = 0, rms_m = 0;      ///< finest level, before the first / after the last step [m]
  int iterations = 0;                       ///< steps over all levels
  double time_ms = 0;                       ///< ray cast + ICP of this frame, wall clock [ms]
  double cpu_ms = 0;                        ///< the same, CPU time of the calling thread [ms]
  double cast_cpu_ms = 0;                   ///< of cpu_ms, the ray cast [ms]
  Transform T_W_C = Transform::Identity();  ///< the pose used (tracked, or the prediction when lost)
  /// The record with T_W_C as "t_m" [x, y, z] and "q_xyzw" (TUM order).
  nlohmann::json toJson() const;
};

class FrameTracker {
 public:
  /// `reported_poses`: the frames' T_W_C are measurements to refine (else ignored).
  FrameTracker(TrackerParams p, bool reported_poses, double min_depth_m, double max_depth_m);
  /// The pose to integrate `frame` with, or nullopt when the frame is lost and must not be
  /// integrated. The first frame defines the world (its reported pose, the identity without poses).
  std::optional<Transform> track(const TsdfVolume& model, const DepthFrame& frame, const Intrinsics& k);
  const std::vector<TrackedFrame>& frames() const { return frames_; }

 private:
  TrackerParams p_;
  bool reported_;
  double zmin_, zmax_;
  std::optional<Transform> last_, last_reported_;
  Transform velocity_ = Transform::Identity();  ///< last_^-1-side motion of the last step
  int coasted_ = 0;                             ///< lost frames in a row predicted by coasting
  std::vector<TrackedFrame> frames_;
};

/// fuseSequence with tracking: each frame of [first, last) is tracked against the volume
/// so far (FrameTracker; reported poses used when `reported_poses`) and integrated at the
/// tracked pose unless lost. Bounds: params.bounds, else autoBounds of the first frame
/// alone (later frames' poses are not known in advance), enlarged by `auto_margin_m`.
/// Records "load", "track" and "integrate" stages in `timer`.
FusionResult fuseSequenceTracked(const Sequence& seq, const FusionParams& params, const sensor::NoiseModel& noise,
                                 const TrackerParams& tracker, bool reported_poses, std::vector<TrackedFrame>& frames,
                                 StageTimer* timer = nullptr, size_t first = 0, size_t last = static_cast<size_t>(-1),
                                 double auto_margin_m = 0.25);

/// False when the reader says the frames carry no poses (metadata extra "poses" starting
/// with "none", as `bag:` without poses=): every frame then has the identity pose.
bool sequenceHasPoses(const Sequence& seq);

/// "t tx ty tz qx qy qz qw" lines (TUM RGB-D format) of the tracked frames, with a header
/// comment; lost frames are left out (TUM tools associate by timestamp).
std::string tumTrajectory(const std::vector<TrackedFrame>& frames);

}  // namespace probgrasp::fusion
