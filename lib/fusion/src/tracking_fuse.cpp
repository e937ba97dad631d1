// fuseSequenceTracked: the fusion loop with frame-to-model tracking before each integration.
#include <spdlog/spdlog.h>

#include "frame_range.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/fusion/tracking.hpp"

namespace probgrasp::fusion {

FusionResult fuseSequenceTracked(const Sequence& seq, const FusionParams& params_in, const sensor::NoiseModel& noise,
                                 const TrackerParams& tracker_params, bool reported_poses,
                                 std::vector<TrackedFrame>& frames, StageTimer* timer, size_t first, size_t last,
                                 double auto_margin_m) {
  last = clampFrameRange(seq, first, last);
  FusionParams params = withSensorLimits(params_in, noise);  // the bounds and the tracker use the sensor's range
  if (!params.bounds) {
    // The trajectory is what tracking finds out, so the box comes from the first frame
    // (with poses: from all reported frames) plus a margin for where the camera goes.
    StageTimer::Scope s(timer, "bounds");
    Eigen::AlignedBox3d box = autoBounds(seq, params, first, reported_poses ? last : first + 1);
    if (!reported_poses) {
      // The tracker's world is then the first camera: the box in that frame (a superset).
      const Transform to_camera = seq.frame(first).T_W_C.inverse();
      Eigen::AlignedBox3d in_camera;
      for (int c = 0; c < 8; ++c)
        in_camera.extend(to_camera * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
      box = in_camera;
    }
    box.min().array() -= auto_margin_m;
    box.max().array() += auto_margin_m;
    params.bounds = box;
  }
  FusionResult result;
  result.integrator = makeIntegrator(params, noise);
  FrameTracker tracker(tracker_params, reported_poses, params.min_depth_m, params.max_depth_m);
  Progress progress("fuse+track " + variantName(params.variant), last - first);
  for (size_t i = first; i < last; ++i) {
    DepthFrame frame;
    {
      StageTimer::Scope s(timer, "load");
      frame = seq.frame(i);
    }
    std::optional<Transform> pose;
    {
      StageTimer::Scope s(timer, "track");
      pose = tracker.track(result.integrator->volume(), frame, seq.intrinsics());
    }
    if (pose) {
      frame.T_W_C = *pose;
      StageTimer::Scope s(timer, "integrate");
      result.integrator->integrate(frame, seq.intrinsics());
      ++result.frames_fused;
    }
    progress.advance();
  }
  progress.finish();
  frames = tracker.frames();
  return result;
}

}  // namespace probgrasp::fusion
