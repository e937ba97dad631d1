// The gripper's sample points for the pose resolution (pose_resolution.hpp,
// GripperSamples): the volume points of the boxes, the near-axis subset, the probe order
// and the bricks.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "probgrasp/grasp/pose_resolution.hpp"

namespace probgrasp::grasp {
namespace {

// Bricks of sample points: each box's lattice (GripperModel::volumePoints) cut into cubes
// of kBrickSpacings^3 points, each brick with its points' bounding box. Bricks of the boxes
// from `first_point` on, in box order, or (palm) front face first.
constexpr int kBrickSpacings = 4;

void appendBricks(const std::vector<Eigen::Vector3d>& pts, size_t first_point,
                  const std::vector<Eigen::Vector3i>& lattice, bool front_first, GripperSamples& s) {
  const int B = kBrickSpacings;
  std::vector<GripperSamples::Brick> boxes;         // begin/end filled when appended
  std::vector<std::vector<std::uint32_t>> members;  // each ascending
  size_t base = first_point;
  for (const Eigen::Vector3i& n : lattice) {
    for (int k0 = 0; k0 < n.z(); k0 += B)
      for (int j0 = 0; j0 < n.y(); j0 += B)
        for (int i0 = 0; i0 < n.x(); i0 += B) {
          std::vector<std::uint32_t> m;
          for (int k = k0; k < std::min(n.z(), k0 + B); ++k)
            for (int j = j0; j < std::min(n.y(), j0 + B); ++j)
              for (int i = i0; i < std::min(n.x(), i0 + B); ++i)
                m.push_back(static_cast<std::uint32_t>(base + i + size_t(n.x()) * (j + size_t(n.y()) * k)));
          Eigen::Vector3d lo = pts[m[0]], hi = lo;
          for (const std::uint32_t i : m) {
            lo = lo.cwiseMin(pts[i]);
            hi = hi.cwiseMax(pts[i]);
          }
          GripperSamples::Brick b;
          b.centre = 0.5 * (lo + hi);
          b.half = 0.5 * (hi - lo);
          boxes.push_back(b);
          members.push_back(std::move(m));
        }
    base += size_t(n.x()) * n.y() * n.z();
  }
  std::vector<size_t> order(boxes.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = j;
  if (front_first)
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return boxes[a].centre.z() > boxes[b].centre.z(); });
  for (const size_t j : order) {
    GripperSamples::Brick b = boxes[j];
    b.begin = static_cast<std::uint32_t>(s.brick_points.size());
    s.brick_points.insert(s.brick_points.end(), members[j].begin(), members[j].end());
    b.end = static_cast<std::uint32_t>(s.brick_points.size());
    s.bricks.push_back(b);
  }
}

// Sample points on the closing axis (x = z = 0 in the TCP frame): every pose of the half
// circle maps them to the same world point. Looser: points within `radius` of the axis,
// whose positions under the poses of one pair may still fall into a single voxel (checked
// per pair in axisRejects).
std::vector<std::uint32_t> nearAxisPoints(const std::vector<Eigen::Vector3d>& pts, double radius) {
  std::vector<std::uint32_t> out;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].x() * pts[i].x() + pts[i].z() * pts[i].z() <= radius * radius)
      out.push_back(static_cast<std::uint32_t>(i));
  return out;
}

}  // namespace

GripperSamples sampleGripper(const GripperModel& g, double opening_m, double spacing_m) {
  GripperSamples s;
  s.opening_m = opening_m;
  // Fingers first: they reach into the object's neighbourhood and usually cause the
  // rejection, so the early exit of eq 108 comes sooner. (The order does not change which
  // poses are free; the sums of free poses are over the same points.)
  GripperModel fingers = g, palm = g;
  fingers.boxes.clear();
  palm.boxes.clear();
  for (const GripperBox& b : g.boxes) (b.finger != 0 ? fingers : palm).boxes.push_back(b);
  std::vector<Eigen::Vector3i> finger_lattice, palm_lattice;
  s.points_tcp = fingers.volumePoints(opening_m, spacing_m, &finger_lattice);
  const std::vector<Eigen::Vector3d> rest = palm.volumePoints(opening_m, spacing_m, &palm_lattice);
  s.points_tcp.insert(s.points_tcp.end(), rest.begin(), rest.end());
  // Half a voxel: beyond that the 19 positions of a point rarely share a voxel.
  s.near_axis = nearAxisPoints(s.points_tcp, 0.5 * spacing_m);
  // Probe order: the fingers as they are, then the palm from its front face (largest z,
  // next to the object) backwards; the far back of the palm rarely reads below 1.
  const size_t nf = s.points_tcp.size() - rest.size();
  s.probe_order.resize(s.points_tcp.size());
  for (size_t i = 0; i < s.probe_order.size(); ++i) s.probe_order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(s.probe_order.begin() + static_cast<std::ptrdiff_t>(nf), s.probe_order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return s.points_tcp[a].z() > s.points_tcp[b].z(); });
  appendBricks(s.points_tcp, 0, finger_lattice, false, s);
  appendBricks(s.points_tcp, nf, palm_lattice, true, s);
  return s;
}

}  // namespace probgrasp::grasp
