#pragma once
// The pose resolution's exact shortcuts, switchable for the tests and the ablation bench
// only (not installed; tests and benches reach it through the probgrasp_grasp_internal
// target). Every combination gives the same answers (tests/grasp/test_pose_resolution.cpp):
//   exhaustive      evaluate every pose of the half circle in full (the reference);
//   axis_rejection  reject the whole half circle when a sample point in one voxel under
//                   every pose reads <= 0;
//   probe_order     read the points in GripperSamples::probe_order (else their own order);
//   hints           read the points that rejected recent poses first;
//   brick_skipping  with a PoseValueGrid, skip the bricks of points whose box maps into
//                   grid tiles that read exactly 1 (each such point adds nothing to the
//                   eq 109 deficit and cannot lower the minimum).
#include <cstdint>

namespace probgrasp::grasp::tuning {

struct PoseTuning {
  bool exhaustive = false;
  bool axis_rejection = true;
  bool probe_order = true;
  bool hints = true;
  bool brick_skipping = true;
};

/// The tuning every PoseResolver uses (process-wide; the default outside tests).
PoseTuning poseTuning();

/// Sets the tuning for its lifetime (not nested across threads: tests and benches only).
class ScopedPoseTuning {
 public:
  explicit ScopedPoseTuning(const PoseTuning& t);
  ~ScopedPoseTuning();
  ScopedPoseTuning(const ScopedPoseTuning&) = delete;
  ScopedPoseTuning& operator=(const ScopedPoseTuning&) = delete;

 private:
  PoseTuning previous_;
};

}  // namespace probgrasp::grasp::tuning
