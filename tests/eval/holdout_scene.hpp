#pragma once
// A small noise-free scene for the held-out tests: a sphere (r 6 cm) in front of a plane
// (z = 0.6 m), 9 cameras 0.5-0.6 m away along a short arc, 64 x 48 px, depth from exact
// ray intersections (no renderer, no fusion code involved).
#include <cmath>
#include <optional>
#include <vector>

#include "probgrasp/core/look_at.hpp"
#include "probgrasp/core/sequence.hpp"

namespace probgrasp::holdout_test {

inline Intrinsics sceneIntrinsics() {
  Intrinsics k;
  k.width = 64;
  k.height = 48;
  k.fx = k.fy = 80;
  k.cx = 31.5;
  k.cy = 23.5;
  k.depth_unit_m = 1e-4;  // the dir: copy keeps depth to 0.1 mm
  return k;
}

/// z along the optical axis of the first hit of the ray o + s d (d = R (x, y, 1)), 0 = none.
inline double firstHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = 0;
  const auto keep = [&](double s) {
    if (s > 0 && (best == 0 || s < best)) best = s;
  };
  if (std::abs(d.z()) > 1e-12) keep((0.6 - o.z()) / d.z());  // plane z = 0.6
  const Eigen::Vector3d c(0, 0, 0.5);
  const double r = 0.06, a = d.squaredNorm(), b = 2 * (o - c).dot(d), cc = (o - c).squaredNorm() - r * r;
  const double disc = b * b - 4 * a * cc;
  if (disc >= 0) keep((-b - std::sqrt(disc)) / (2 * a));
  return best;
}

/// Frame i of the scene; `shift_m` is added to every valid depth (a corrupted frame).
inline DepthFrame sceneFrame(int i, double shift_m = 0) {
  const Intrinsics k = sceneIntrinsics();
  DepthFrame f;
  f.index = i;
  f.timestamp_s = i;
  const Eigen::Vector3d eye(-0.08 + 0.02 * i, 0.01 * (i % 2), 0.0);
  f.T_W_C = lookAt(eye, Eigen::Vector3d(0, 0, 0.55));
  f.depth = DepthImage(k.width, k.height, 0.f);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = f.T_W_C.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double z = firstHit(f.T_W_C.translation(), d);
      if (z > 0) f.depth(u, v) = static_cast<float>(z + shift_m);
    }
  return f;
}

/// The 9-frame scene; frames listed in `corrupted` get their depth shifted by shift_m.
inline InMemorySequence scene(const std::vector<int>& corrupted = {}, double shift_m = 0.01,
                              const std::string& name = "holdout-sphere") {
  std::vector<DepthFrame> frames;
  for (int i = 0; i < 9; ++i) {
    bool c = false;
    for (int j : corrupted) c = c || j == i;
    frames.push_back(sceneFrame(i, c ? shift_m : 0));
  }
  SequenceMetadata meta;
  meta.spec = "memory:" + name;
  meta.kind = "memory";
  meta.name = name;
  meta.sensor = "constant";
  return InMemorySequence(meta, sceneIntrinsics(), std::move(frames));
}

}  // namespace probgrasp::holdout_test
