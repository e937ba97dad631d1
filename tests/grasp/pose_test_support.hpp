#pragma once
// One-call forms of PoseResolver for the pose-resolution tests: a fresh resolver per call
// (no hints from earlier pairs), optionally under a tuning of the shortcuts.
#include "pose_resolution_tuning.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

namespace pose_test {

using probgrasp::grasp::GripperSamples;
using probgrasp::grasp::PoseParams;
using probgrasp::grasp::PoseResolver;
using probgrasp::grasp::PoseValue;
using probgrasp::grasp::ResolvedPose;
using probgrasp::grasp::tuning::PoseTuning;
using probgrasp::grasp::tuning::ScopedPoseTuning;

/// Every pose evaluated in full: the reference of the bounded search.
inline PoseTuning exhaustive() {
  PoseTuning t;
  t.exhaustive = true;
  return t;
}

/// Source: a TsdfVolume or a PoseValueGrid.
template <class Source>
ResolvedPose resolveOnce(const Source& src, const GripperSamples& s, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const PoseParams& pp) {
  return PoseResolver(src, s, pp).resolve(p1, p2);
}
template <class Source>
ResolvedPose resolveOnce(const Source& src, const GripperSamples& s, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const PoseParams& pp, const PoseTuning& t) {
  const ScopedPoseTuning scoped(t);
  return PoseResolver(src, s, pp).resolve(p1, p2);
}
template <class Source>
PoseValue evaluateOnce(const Source& src, const GripperSamples& s, const Eigen::Isometry3d& T_W_tcp,
                       const PoseParams& pp) {
  return PoseResolver(src, s, pp).evaluate(T_W_tcp);
}

}  // namespace pose_test
