// The eq 108 blocker census (blockers.hpp).
#include "probgrasp/sim/blockers.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "probgrasp/grasp/contacts.hpp"
#include "probgrasp/grasp/pairs.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

namespace probgrasp::sim {
namespace {

enum Class {
  kOutside,
  kUnobservedBelow,
  kUnobservedAbove,
  kMeasuredBelow,
  kMeasuredTarget,
  kMeasuredOther,
  kLowWeight,
  kClasses
};
constexpr std::array<const char*, kClasses> kNames = {"outside",
                                                      "unobserved_below_table",
                                                      "unobserved_above_table",
                                                      "measured_below_table",
                                                      "measured_target",
                                                      "measured_other",
                                                      "low_weight"};

}  // namespace

nlohmann::json explainBlockers(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                               const Eigen::AlignedBox3d& box, const grasp::GripperModel& gripper,
                               const stats::FcLut& lut, const grasp::GraspParams& gp, double min_weight,
                               double opening_m, double table_z_m, int top_pairs) {
  const grasp::ContactSet cs = grasp::extractContacts(vol, fp, box, gp.contacts);
  grasp::PairParams pp = gp.pairs;
  pp.max_width_m = std::min(pp.max_width_m, gripper.max_opening_m);
  std::vector<grasp::ContactPair> pairs = grasp::findPairs(cs.contacts, lut, pp);
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const grasp::ContactPair& a, const grasp::ContactPair& b) { return a.p_fc > b.p_fc; });
  if (static_cast<int>(pairs.size()) > top_pairs) pairs.resize(static_cast<size_t>(top_pairs));

  grasp::PoseParams poses = gp.poses;
  poses.min_weight = min_weight;
  const double h = vol.voxelSize();
  const grasp::GripperSamples s = grasp::sampleGripper(gripper, opening_m, h);
  // Which points are fingers: sampleGripper lists the finger boxes' points first.
  size_t finger_points = 0;
  {
    grasp::GripperModel fingers = gripper;
    fingers.boxes.clear();
    for (const grasp::GripperBox& b : gripper.boxes)
      if (b.finger != 0) fingers.boxes.push_back(b);
    finger_points = fingers.volumePoints(opening_m, h).size();
  }
  const Eigen::AlignedBox3d vbox = vol.box();
  const bool has_table = std::isfinite(table_z_m);
  std::vector<Eigen::Vector3d> one(1);
  auto classify = [&](const Eigen::Vector3d& w) -> int {
    if (!vbox.contains(w)) return kOutside;
    const bool below = has_table && w.z() < table_z_m;
    const std::optional<fusion::VoxelValue> v = vol.voxel(vol.voxelIndex(w));
    if (!v || !(v->W > 0)) return below ? kUnobservedBelow : kUnobservedAbove;
    if (min_weight > 0 && v->W < min_weight) return kLowWeight;
    if (has_table && w.z() < table_z_m + h) return kMeasuredBelow;
    return box.contains(w) ? kMeasuredTarget : kMeasuredOther;
  };

  nlohmann::json out;
  out["pairs_examined"] = pairs.size();
  out["points"] = s.points_tcp.size();
  std::array<long, kClasses> total{}, finger{}, palm{};
  nlohmann::json per_pair = nlohmann::json::array();
  int free_poses = 0;
  for (const grasp::ContactPair& pr : pairs) {
    const Eigen::Vector3d p1 = cs.contacts[pr.a].position, p2 = cs.contacts[pr.b].position;
    long best = std::numeric_limits<long>::max();
    std::array<long, kClasses> best_f{}, best_p{};
    double best_phi_deg = 0;
    const std::vector<Eigen::Isometry3d> T = grasp::approachPoses(p1, p2, poses);
    for (size_t k = 0; k < T.size(); ++k) {
      std::array<long, kClasses> f{}, p{};
      long n = 0;
      for (size_t i = 0; i < s.points_tcp.size(); ++i) {
        one[0] = s.points_tcp[i];
        if (grasp::minValueOf(vol, poses, one, T[k], false) > 0) continue;
        const int c = classify(T[k] * s.points_tcp[i]);
        (i < finger_points ? f : p)[static_cast<size_t>(c)]++;
        ++n;
      }
      if (n == 0) ++free_poses;
      if (n < best) {
        best = n;
        best_f = f;
        best_p = p;
        best_phi_deg = static_cast<double>(k) * poses.angle_step_rad * 180.0 / M_PI;
      }
    }
    nlohmann::json j;
    j["p_fc"] = pr.p_fc;
    j["width_m"] = pr.width_m;
    j["tcp_z_m"] = 0.5 * (p1.z() + p2.z());
    j["best_pose_phi_deg"] = best_phi_deg;
    j["best_pose_blocking_points"] = best;
    nlohmann::json cls;
    for (int c = 0; c < kClasses; ++c) {
      total[c] += best_f[c] + best_p[c];
      finger[c] += best_f[c];
      palm[c] += best_p[c];
      if (best_f[c] + best_p[c] > 0) cls[kNames[c]] = {{"finger", best_f[c]}, {"palm", best_p[c]}};
    }
    j["classes"] = cls;
    per_pair.push_back(j);
  }
  out["free_poses"] = free_poses;
  nlohmann::json t;
  for (int c = 0; c < kClasses; ++c)
    if (total[c] > 0) t[kNames[c]] = {{"finger", finger[c]}, {"palm", palm[c]}};
  out["best_poses_total"] = t;
  out["pairs"] = per_pair;
  return out;
}

}  // namespace probgrasp::sim
