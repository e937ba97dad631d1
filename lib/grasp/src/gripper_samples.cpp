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
// of kBrickSpacings^3 points, each brick with its points' bounding box; the bricks in
// groups of kGroupBricks^3 neighbours with the group's bounding box. Groups of the boxes
// from `first_point` on, in box order, or (palm) front face first; bricks within a group
// in the same order.
constexpr int kBrickSpacings = 4;
constexpr int kGroupBricks = 2;

GripperSamples::Brick boundsOf(const std::vector<Eigen::Vector3d>& pts, const std::vector<std::uint32_t>& m) {
  Eigen::Vector3d lo = pts[m[0]], hi = lo;
  for (const std::uint32_t i : m) {
    lo = lo.cwiseMin(pts[i]);
    hi = hi.cwiseMax(pts[i]);
  }
  GripperSamples::Brick b;
  b.centre = 0.5 * (lo + hi);
  b.half = 0.5 * (hi - lo);
  return b;
}

void appendBricks(const std::vector<Eigen::Vector3d>& pts, size_t first_point,
                  const std::vector<Eigen::Vector3i>& lattice, bool front_first, GripperSamples& s) {
  const int B = kBrickSpacings, G = kGroupBricks;
  struct Group {
    GripperSamples::Brick box;                        // the group's bounds
    std::vector<GripperSamples::Brick> bricks;        // begin/end filled when appended
    std::vector<std::vector<std::uint32_t>> members;  // each ascending
  };
  std::vector<Group> groups;
  size_t base = first_point;
  for (const Eigen::Vector3i& n : lattice) {
    for (int k1 = 0; k1 < n.z(); k1 += B * G)
      for (int j1 = 0; j1 < n.y(); j1 += B * G)
        for (int i1 = 0; i1 < n.x(); i1 += B * G) {
          Group grp;
          std::vector<std::uint32_t> all;
          for (int k0 = k1; k0 < std::min(n.z(), k1 + B * G); k0 += B)
            for (int j0 = j1; j0 < std::min(n.y(), j1 + B * G); j0 += B)
              for (int i0 = i1; i0 < std::min(n.x(), i1 + B * G); i0 += B) {
                std::vector<std::uint32_t> m;
                for (int k = k0; k < std::min(n.z(), k0 + B); ++k)
                  for (int j = j0; j < std::min(n.y(), j0 + B); ++j)
                    for (int i = i0; i < std::min(n.x(), i0 + B); ++i)
                      m.push_back(static_cast<std::uint32_t>(base + i + size_t(n.x()) * (j + size_t(n.y()) * k)));
                grp.bricks.push_back(boundsOf(pts, m));
                all.insert(all.end(), m.begin(), m.end());
                grp.members.push_back(std::move(m));
              }
          grp.box = boundsOf(pts, all);
          groups.push_back(std::move(grp));
        }
    base += size_t(n.x()) * n.y() * n.z();
  }
  auto frontFirst = [&](std::vector<size_t>& order, auto centreOf) {
    for (size_t j = 0; j < order.size(); ++j) order[j] = j;
    if (front_first)
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return centreOf(a) > centreOf(b); });
  };
  std::vector<size_t> gorder(groups.size());
  frontFirst(gorder, [&](size_t j) { return groups[j].box.centre.z(); });
  for (const size_t gj : gorder) {
    Group& grp = groups[gj];
    GripperSamples::BrickGroup out;
    out.centre = grp.box.centre;
    out.half = grp.box.half;
    out.begin = static_cast<std::uint32_t>(s.bricks.size());
    std::vector<size_t> border(grp.bricks.size());
    frontFirst(border, [&](size_t j) { return grp.bricks[j].centre.z(); });
    for (const size_t j : border) {
      GripperSamples::Brick b = grp.bricks[j];
      b.begin = static_cast<std::uint32_t>(s.brick_points.size());
      s.brick_points.insert(s.brick_points.end(), grp.members[j].begin(), grp.members[j].end());
      b.end = static_cast<std::uint32_t>(s.brick_points.size());
      s.bricks.push_back(b);
    }
    out.end = static_cast<std::uint32_t>(s.bricks.size());
    s.groups.push_back(out);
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
