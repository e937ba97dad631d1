// The grasp planner (planner.hpp): contacts -> pairs -> pose resolution -> reachability.
#include "probgrasp/grasp/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>

#include "approach_sweep.hpp"
#include "arm_environment.hpp"
#include "contact_crossings.hpp"
#include "incremental_sort.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::grasp {
namespace {

// A pair in resolution order with the key the evaluator ranks it by before its pose is
// known (probabilistic: P_fc; antipodal-energy: 1/E_g; cluster: eq 19 pair score, the
// cluster quality of eq 20 needs the resolved pose and is computed afterwards).
// Largest region copied into a PoseValueGrid (64 MB of floats).
constexpr double kMaxGridVoxels = 16.0e6;

struct RankedPair {
  size_t pair = 0;
  double key = 0;
};

double preScore(Evaluator e, const ContactPair& pr, const std::vector<Contact>& c, const GraspParams& p) {
  switch (e) {
    case Evaluator::Probabilistic:
      return pr.p_fc;
    case Evaluator::AntipodalEnergy:
      return energyScore(c[pr.a], c[pr.b], p.energy);
    case Evaluator::Cluster:
      return pairScore(c[pr.a], c[pr.b]);
  }
  return 0;
}

// Ranking of resolved grasps: feasible first, then the evaluator's score, then (for the
// probabilistic evaluator, whose score is P_fc) the eq 109 sum, then the contact indices.
bool rankedBefore(const Grasp& x, const Grasp& y) {
  if (x.feasible != y.feasible) return x.feasible;
  if (x.score != y.score) return x.score > y.score;
  if (x.tsdf_sum != y.tsdf_sum) return x.tsdf_sum > y.tsdf_sum;
  if (x.contact_index[0] != y.contact_index[0]) return x.contact_index[0] < y.contact_index[0];
  return x.contact_index[1] < y.contact_index[1];
}

void checkReachability(const Reachability& reach, Grasp& g, const GripperModel& gripper) {
  g.checks.ik = false;
  const robot::RobotModel& m = *reach.robot;
  const Eigen::VectorXd seed = reach.seed.size() == m.dof() ? reach.seed : m.ready;
  const Eigen::Isometry3d T_B_W = reach.T_W_base.inverse();
  const Eigen::Isometry3d T_tcp_flange = gripper.T_flange_tcp.inverse();
  // A parallel-jaw grasp is the same grasp with the fingers swapped (the TCP frame turned
  // by pi about its approach axis); the Panda's joint 7 cannot turn the hand all the way
  // round, so the flipped frame is tried when the first has no IK solution.
  for (int flip = 0; flip < 2; ++flip) {
    Eigen::Isometry3d T = g.T_W_tcp;
    if (flip) T.linear() = T.linear() * Eigen::Vector3d(-1, -1, 1).asDiagonal();
    const robot::IkResult ik = robot::solveIk(m, T_B_W * T * T_tcp_flange, seed, reach.ik);
    if (!ik.ok) continue;
    g.ik_ok = true;
    g.checks.ik = true;
    g.q = ik.q;
    if (flip) {
      g.T_W_tcp = T;
      std::swap(g.contact[0], g.contact[1]);
      std::swap(g.normal[0], g.normal[1]);
      std::swap(g.contact_index[0], g.contact_index[1]);
    }
    g.configuration_valid = solutionAccepted(reach, ik.q);
    g.checks.joint_valid = g.configuration_valid;
    if (g.configuration_valid) return;
  }
}

// The samples depend only on the boxes, the opening and the spacing; a replay plans every
// step with the same gripper and volume, so the last set is kept per thread (about 0.4 ms
// per call for the Panda hand at 3.75 mm).
bool sameBoxes(const std::vector<GripperBox>& a, const std::vector<GripperBox>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].finger != b[i].finger || a[i].size_m != b[i].size_m ||
        !(a[i].T_tcp_box.matrix() == b[i].T_tcp_box.matrix()))
      return false;
  return true;
}

const GripperSamples& cachedSamples(const GripperModel& g, double opening_m, double spacing_m) {
  struct Entry {
    std::vector<GripperBox> boxes;
    double opening = -1, spacing = -1;
    GripperSamples samples;
  };
  thread_local Entry last;
  if (!(last.opening == opening_m && last.spacing == spacing_m && sameBoxes(last.boxes, g.boxes))) {
    last.samples = sampleGripper(g, opening_m, spacing_m);
    last.boxes = g.boxes;
    last.opening = opening_m;
    last.spacing = spacing_m;
  }
  return last.samples;
}

// The gripper with every box replaced by its TCP-frame bounding box extended `back_m`
// along -z: it covers the boxes' sweep from the pre-grasp pose to the grasp (conservative
// for the rotated finger boxes).
GripperModel sweptBackwards(const GripperModel& g, double back_m) {
  GripperModel s = g;
  for (GripperBox& b : s.boxes) {
    const Eigen::Vector3d half = b.T_tcp_box.linear().cwiseAbs() * (0.5 * b.size_m);
    Eigen::Vector3d c = b.T_tcp_box.translation();
    b.size_m = 2 * half + Eigen::Vector3d(0, 0, back_m);
    c.z() -= 0.5 * back_m;
    b.T_tcp_box = Eigen::Isometry3d::Identity();
    b.T_tcp_box.translation() = c;
  }
  return s;
}

// The approach sweep's samples (the hand swept back by back_m, fingers at the maximum
// opening) bricked once per thread, like cachedSamples: about 67k points for the Panda hand
// at 3.75 mm.
const detail::BrickedSweep& cachedSweep(const GripperModel& g, double back_m, double spacing_m) {
  struct Entry {
    std::vector<GripperBox> boxes;
    double opening = -1, spacing = -1, back = -1;
    std::optional<detail::BrickedSweep> sweep;
  };
  thread_local Entry last;
  if (!(last.sweep && last.opening == g.max_opening_m && last.spacing == spacing_m && last.back == back_m &&
        sameBoxes(last.boxes, g.boxes))) {
    last.sweep.emplace(sampleGripper(sweptBackwards(g, back_m), g.max_opening_m, spacing_m));
    last.boxes = g.boxes;
    last.opening = g.max_opening_m;
    last.spacing = spacing_m;
    last.back = back_m;
  }
  return *last.sweep;
}

// The gripper's boxes at `opening_m` under T_W_tcp, in world (the lift check).
std::vector<detail::WorldBox> worldBoxes(const GripperModel& g, double opening_m, const Eigen::Isometry3d& T_W_tcp) {
  std::vector<detail::WorldBox> out;
  for (const GripperBox& b : g.boxesAt(opening_m)) out.push_back({T_W_tcp * b.T_tcp_box, 0.5 * b.size_m});
  return out;
}

// The samples with the gripper moved by dz along the approach axis (a finger depth of
// ExecutionParams::standoffs_m): the points and bricks shift; the on-axis rejection does
// not hold for shifted points, so near_axis is cleared.
GripperSamples shifted(const GripperSamples& s, double dz) {
  GripperSamples out = s;
  for (Eigen::Vector3d& q : out.points_tcp) q.z() += dz;
  for (GripperSamples::Brick& b : out.bricks) b.centre.z() += dz;
  for (GripperSamples::BrickGroup& b : out.groups) b.centre.z() += dz;
  out.near_axis.clear();
  return out;
}

// Lowest height above the plane of the gripper's boxes at `opening_m` under T_W_tcp (a
// box's lowest point is one of its corners).
double lowestPoint(const GripperModel& g, double opening_m, const Eigen::Isometry3d& T_W_tcp,
                   const SupportPlane& plane) {
  double lo = std::numeric_limits<double>::infinity();
  for (const GripperBox& b : g.boxesAt(opening_m))
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c((k & 1 ? 0.5 : -0.5) * b.size_m.x(), (k & 2 ? 0.5 : -0.5) * b.size_m.y(),
                              (k & 4 ? 0.5 : -0.5) * b.size_m.z());
      lo = std::min(lo, plane.height(T_W_tcp * (b.T_tcp_box * c)));
    }
  return lo;
}

// The same grasp within the NMS thresholds: TCPs closer than d_m and rotations closer than
// angle_rad, the rotation compared also with the fingers swapped (pi about z).
bool similar(const Grasp& a, const Grasp& b, const ExecutionParams& e) {
  if ((a.T_W_tcp.translation() - b.T_W_tcp.translation()).norm() >= e.nms_distance_m) return false;
  const Eigen::Matrix3d R = a.T_W_tcp.linear().transpose() * b.T_W_tcp.linear();
  const Eigen::Matrix3d Rs = R * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const double angle = std::min(Eigen::AngleAxisd(R).angle(), Eigen::AngleAxisd(Rs).angle());
  return angle < e.nms_angle_rad;
}

}  // namespace

std::string GraspResult::emptyReason() const {
  if (!grasps.empty()) return "";
  char buf[512];
  if (pairs == 0) {
    if (evaluator == Evaluator::Probabilistic)
      std::snprintf(buf, sizeof buf, "no contact pair passed P_thr = %.3g (best P_fc %.4g; %zu contacts)", p_threshold,
                    best_p_fc, contacts.kept);
    else
      std::snprintf(buf, sizeof buf, "no contact pair passed the antipodal test (eq 11; %zu contacts)", contacts.kept);
    return buf;
  }
  std::string why;
  for (const auto& [reason, n] : removed) why += (why.empty() ? "" : ", ") + reason + " " + std::to_string(n);
  std::snprintf(buf, sizeof buf,
                "no grasp passed every check: %zu pairs passed (best P_fc %.4g), %zu resolved, %zu free by eq 108; "
                "removed by: %s; the best candidate was removed by %s",
                pairs, best_p_fc, pairs_resolved, collision_free, why.empty() ? "none" : why.c_str(),
                first_removal.empty() ? "none" : first_removal.c_str());
  return buf;
}

bool solutionAccepted(const Reachability& reach, const Eigen::VectorXd& q) {
  if (reach.map && reach.map_min_distance_rad > 0) {
    std::vector<std::uint32_t> idx;
    std::vector<float> dist;
    reach.map->knn(q, 1, idx, dist);
    if (!idx.empty() && dist[0] < reach.map_min_distance_rad) return false;
  }
  return !robot::solutionInvalid(*reach.robot, reach.validity, q);
}

GraspResult planGrasps(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Eigen::AlignedBox3d& box,
                       const GripperModel& gripper, const stats::FcLut& lut, const GraspParams& p,
                       const Reachability* reach, StageTimer* timer) {
  if (box.isEmpty() || (box.sizes().array() <= 0).any()) throwUsageError("planGrasps::box", "the target box is empty");
  if (p.max_grasps < 1) throwUsageError("GraspParams::max_grasps", "must be >= 1");
  if (p.max_pairs_resolved < 1) throwUsageError("GraspParams::max_pairs_resolved", "must be >= 1");
  if (reach && !reach->robot) throwUsageError("Reachability::robot", "reachability without a robot model");
  GraspResult out;

  ContactSet cs;
  {
    StageTimer::Scope s(timer, "contacts");
    cs = extractContacts(vol, fp, box, p.contacts);
  }
  out.contacts = cs.stats;
  const std::vector<Contact>& c = cs.contacts;

  std::vector<ContactPair> pairs;
  std::vector<RankedPair> order;
  {
    StageTimer::Scope s(timer, "pairs");
    PairParams pp = p.pairs;
    pp.max_width_m = std::min(pp.max_width_m, gripper.max_opening_m);
    pairs = p.evaluator == Evaluator::Probabilistic ? findPairs(c, lut, pp) : findAntipodalPairs(c, pp);
    order.resize(pairs.size());
    float best = 0.f;
    for (size_t i = 0; i < pairs.size(); ++i) {
      order[i] = {i, preScore(p.evaluator, pairs[i], c, p)};
      best = std::max(best, pairs[i].p_fc);
    }
    // The true maximum over all pairs within the opening: every pair above P_thr passed,
    // so only when none did is there something to search (the replay timeline shows the
    // best P_fc rising towards P_thr). The deterministic evaluators have no P_fc.
    if (p.evaluator == Evaluator::Probabilistic && pairs.empty()) best = bestPairProbability(c, lut, pp);
    out.best_p_fc = static_cast<double>(best);
  }
  out.pairs = pairs.size();

  std::vector<Grasp> found;
  const double h = vol.voxelSize();
  const GripperSamples& max_open = [&]() -> const GripperSamples& {
    StageTimer::Scope s(timer, "samples");
    return cachedSamples(gripper, gripper.max_opening_m, h);
  }();
  // Every TCP lies in the box (it is the midpoint of two contacts inside it), so the
  // gripper's points stay within the box grown by their largest distance from the TCP:
  // copy that region's eq 18 values once (PoseValueGrid) unless it would be huge (fine
  // volumes), then the look-ups read the volume itself. The results are the same.
  double reach_m = 0;
  for (const Eigen::Vector3d& q : max_open.points_tcp) reach_m = std::max(reach_m, q.norm());
  Eigen::AlignedBox3d region = box;
  region.min() -= Eigen::Vector3d::Constant(reach_m + h);
  region.max() += Eigen::Vector3d::Constant(reach_m + h);
  region = region.intersection(vol.box());
  // Built on the first resolution (nothing to pay when no pair passes).
  std::optional<PoseValueGrid> grid;
  const bool use_grid = !region.isEmpty() && region.volume() / (h * h * h) <= kMaxGridVoxels;
  // The low-weight gate defaults to the extraction's reliability threshold in weight units
  // (1/sigma_thr^2 for proposed / sensor-model, W_thr otherwise; PoseParams::min_weight).
  PoseParams poses = p.poses;
  if (poses.min_weight < 0) {
    const double w = detail::ThresholdRule::of(fp, true).w_min;
    poses.min_weight = std::isfinite(w) && w > 0 ? w : 0.0;
  }
  out.pose_min_weight = std::max(0.0, poses.min_weight);
  auto resolverOf = [&](const GripperSamples& samples) {
    if (use_grid && !grid) grid.emplace(vol, region, poses);
    return grid ? PoseResolver(*grid, samples, poses) : PoseResolver(vol, samples, poses);
  };
  // The sample sets kept for the whole call (the maximum opening, per finger depth) keep
  // one resolver each, whose rejecting points carry from pair to pair.
  std::map<const GripperSamples*, PoseResolver> resolvers;
  auto resolve = [&](const GripperSamples& samples, bool keep, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if (!keep) return resolverOf(samples).resolve(a, b);
    auto it = resolvers.find(&samples);
    if (it == resolvers.end()) it = resolvers.emplace(&samples, resolverOf(samples)).first;
    return it->second.resolve(a, b);
  };
  const ExecutionParams& ex = p.execution;
  if (ex.standoffs_m.empty()) throwUsageError("standoffs_m", "needs at least one finger depth (0: eq 109 alone)");
  for (double d : ex.standoffs_m)
    if (!std::isfinite(d)) throwUsageError("standoffs_m", "every finger depth must be finite");
  if (!(ex.approach_distance_m >= 0)) throwUsageError("approach_distance_m", "must be >= 0");
  out.evaluator = p.evaluator;
  out.p_threshold = p.pairs.p_threshold;
  out.reachability_checked = reach != nullptr;
  const SupportPlane* plane = ex.check_support_plane && ex.support_plane ? &*ex.support_plane : nullptr;
  const bool approach = ex.check_approach && ex.approach_distance_m > 0;
  const bool lift = ex.check_lift && ex.lift_distance_m > 0;
  // The swept hand of the approach check (fingers at the maximum opening), sampled and
  // bricked once per thread (approach_sweep.hpp).
  const detail::BrickedSweep* swept = nullptr;
  if (approach) {
    StageTimer::Scope s(timer, "samples");
    swept = &cachedSweep(gripper, ex.approach_distance_m, h);
  }
  auto sweepFree = [&](const Eigen::Isometry3d& T) {
    if (use_grid && !grid) grid.emplace(vol, region, poses);
    // The sweep: what was measured decides; never observed space does not block it.
    const bool unknown_free = ex.approach_unknown_blocks == false;
    return grid ? swept->free(*grid, T, unknown_free, ex.eager_checks) : swept->free(vol, poses, T, unknown_free);
  };
  auto remove = [&](const char* reason, bool best_candidate) {
    ++out.removed[reason];
    if (best_candidate && out.first_removal.empty()) out.first_removal = reason;
  };
  const Eigen::Vector3d up = p.poses.up.normalized();
  // The lift and the wrist: the occupied voxels near the target (its box grown by the
  // hand's and the wrist's reach and the longer of the lift and the approach), built on the
  // first candidate that gets there.
  double wrist_reach_m = 0;
  for (const GripperBox& b : gripper.wrist)
    wrist_reach_m = std::max(wrist_reach_m, b.T_tcp_box.translation().norm() + 0.5 * b.size_m.norm());
  std::optional<detail::ArmEnvironment> lift_env;
  auto environmentNear = [&]() -> const detail::ArmEnvironment& {
    if (!lift_env) {
      const double grow = std::max(reach_m, wrist_reach_m) + std::max(ex.lift_distance_m, ex.approach_distance_m) + h;
      Eigen::AlignedBox3d near = box;
      near.min() -= Eigen::Vector3d::Constant(grow);
      near.max() += Eigen::Vector3d::Constant(grow);
      lift_env.emplace(vol, poses.min_weight, &near);
    }
    return *lift_env;
  };
  auto liftFree = [&](const Eigen::Isometry3d& T, double width) {
    return environmentNear().sweepClear(worldBoxes(gripper, width, T), up, ex.lift_distance_m, box);
  };
  // The wrist boxes (GripperModel::wrist), like the arm's capsules: above the plane and
  // clear of the known occupied voxels at the pre-grasp pose, along the approach to the
  // grasp (the object stands still: nothing ignored) and along the lift (the object inside
  // the target box moves with the hand). Heights are linear along each motion: its ends
  // decide the plane.
  const bool wrist = ex.check_wrist && !gripper.wrist.empty();
  auto wristClear = [&](const Eigen::Isometry3d& T) {
    const Eigen::Isometry3d pre = T * Eigen::Translation3d(0, 0, -ex.approach_distance_m);
    const Eigen::Isometry3d lifted = Eigen::Translation3d(ex.lift_distance_m * up) * T;
    std::vector<detail::WorldBox> at_pre, at_grasp;
    for (const GripperBox& b : gripper.wrist) {
      at_pre.push_back({pre * b.T_tcp_box, 0.5 * b.size_m});
      at_grasp.push_back({T * b.T_tcp_box, 0.5 * b.size_m});
    }
    if (plane) {
      GripperModel w;
      w.boxes = gripper.wrist;
      for (const Eigen::Isometry3d& at : {pre, T, lifted})
        if (lowestPoint(w, 0.0, at, *plane) < ex.plane_clearance_m) return false;
    }
    const detail::ArmEnvironment& env = environmentNear();
    const Eigen::AlignedBox3d nothing;  // empty
    return env.sweepClear(at_pre, T.linear().col(2), ex.approach_distance_m, nothing) &&
           env.sweepClear(at_grasp, up, ex.lift_distance_m, box);
  };
  const bool nms = ex.nms_distance_m > 0 && ex.nms_angle_rad > 0;
  // Candidates that a better accepted grasp already covers are not checked further (lazy):
  // needs the pose fixed before the checks (no alternative poses).
  const bool lazy = nms && !ex.eager_checks && ex.alternative_poses == 0;
  std::optional<detail::ArmEnvironment> arm;  // built on the first IK solution
  // The checks beyond eq 108, cheap ones first: support plane, approach sweep, lift, IK,
  // joint validity, arm. `used`: the samples of the winning depth (alternative poses).
  auto check = [&](Grasp& g, const GripperSamples* used, bool best_candidate) {
    {
      StageTimer::Scope s(timer, "execution");
      auto environment = [&](const Eigen::Isometry3d& T, GraspChecks& ch) {
        if (plane) ch.support_plane = lowestPoint(gripper, g.opening_m, T, *plane) >= ex.plane_clearance_m;
        if (approach && ch.all()) ch.approach = sweepFree(T);
        if (lift && ch.all()) {
          // Closed on the object: the hand and the fingers at the expected width, moved up
          // by lift_distance_m, above the plane (the height is linear along the lift: its
          // ends decide) and clear of the occupied voxels outside the target box.
          const Eigen::Isometry3d lifted = Eigen::Translation3d(ex.lift_distance_m * up) * T;
          bool ok = !plane || std::min(lowestPoint(gripper, g.width_m, T, *plane),
                                       lowestPoint(gripper, g.width_m, lifted, *plane)) >= ex.plane_clearance_m;
          ch.lift = ok && liftFree(T, g.width_m);
        }
        if (wrist && ch.all()) ch.wrist = wristClear(T);
      };
      environment(g.T_W_tcp, g.checks);
      if (!g.checks.all() && ex.alternative_poses > 0) {
        // Eq 109's winner fails an environment check: the next best free pose of the half
        // circle (larger sum first, ties in k order) that passes them, else the pair is
        // removed by the winner's failing check.
        std::vector<std::pair<double, Eigen::Isometry3d>> alternatives;
        const PoseResolver at_depth = resolverOf(*used);
        for (const Eigen::Isometry3d& T : approachPoses(g.contact[0], g.contact[1], p.poses)) {
          const PoseValue v = at_depth.evaluate(T);
          if (v.free()) alternatives.emplace_back(v.sum_value, T);
        }
        std::stable_sort(alternatives.begin(), alternatives.end(),
                         [](const auto& x, const auto& y) { return x.first > y.first; });
        int tries = 0;
        for (const auto& [sum, T_mid] : alternatives) {
          if (tries++ >= ex.alternative_poses) break;
          const Eigen::Isometry3d T = T_mid * Eigen::Translation3d(0, 0, g.standoff_m);
          GraspChecks ch;
          ch.hand_free = true;
          environment(T, ch);
          if (!ch.all()) continue;
          g.T_W_tcp = T;
          g.tsdf_sum = sum;
          g.clearance_m = at_depth.evaluate(T_mid).min_value * vol.truncation();
          g.checks = ch;
          break;
        }
      }
      if (g.checks.support_plane && !*g.checks.support_plane)
        remove("support_plane", best_candidate);
      else if (g.checks.approach && !*g.checks.approach)
        remove("approach", best_candidate);
      else if (g.checks.lift && !*g.checks.lift)
        remove("lift", best_candidate);
      else if (g.checks.wrist && !*g.checks.wrist)
        remove("wrist", best_candidate);
    }
    if (p.evaluator == Evaluator::Cluster) g.score = clusterQuality(c, pairs, g.T_W_tcp, p.cluster);
    g.collision_free = g.checks.all();
    if (reach && g.collision_free) {
      StageTimer::Scope s(timer, "ik");
      checkReachability(*reach, g, gripper);
      if (!g.ik_ok)
        remove("ik", best_candidate);
      else if (!g.configuration_valid)
        remove("joint_valid", best_candidate);
      if (g.ik_ok && g.configuration_valid) ++out.reachable;
      if (g.ik_ok && g.configuration_valid && ex.check_arm) {
        if (!arm) arm.emplace(vol, poses.min_weight);
        g.checks.arm_environment = arm->clear(*reach->robot, reach->T_W_base, g.q, plane, ex.plane_clearance_m);
        if (!*g.checks.arm_environment) remove("arm_environment", best_candidate);
      }
    }
    g.feasible = g.checks.all();
    g.T_W_flange = g.T_W_tcp * gripper.T_flange_tcp.inverse();
    g.T_W_pregrasp = g.T_W_tcp * Eigen::Translation3d(0, 0, -ex.approach_distance_m);
  };
  // The first feasible grasp in `found` within the NMS thresholds of g.
  auto similarFeasible = [&](const Grasp& g) {
    return std::find_if(found.begin(), found.end(), [&](const Grasp& f) { return f.feasible && similar(f, g, ex); });
  };
  int feasible = 0;
  bool first_candidate = true;  // the best-ranked pair: its removal reason is reported
  // Resolution order: key descending, then pair index (pairs come sorted by (a, b)), i.e.
  // a stable sort by key. The loop stops after max_grasps feasible grasps that survive the
  // non-maximum suppression, so only the front is sorted, on demand.
  auto before = [](const RankedPair& x, const RankedPair& y) {
    return x.key != y.key ? x.key > y.key : x.pair < y.pair;
  };
  IncrementalSort<RankedPair, decltype(before)> ranked(std::move(order), before);
  std::vector<GripperSamples> shifted_max;  // max_open per standoff, built once
  // Candidates skipped as covered by a better accepted grasp (lazy): whatever their checks
  // say they are not reported as feasible; only when the result has room for infeasible
  // grasps are they checked after all (their order in `found` is restored by the sort).
  std::vector<Grasp> skipped;
  for (size_t next = 0; next < ranked.size(); ++next) {
    if (feasible >= p.max_grasps || out.pairs_resolved >= static_cast<size_t>(p.max_pairs_resolved)) break;
    RankedPair rp;
    {
      StageTimer::Scope s(timer, "ranking");
      rp = ranked.at(next);
    }
    const bool best_candidate = first_candidate;
    first_candidate = false;
    const ContactPair& pr = pairs[rp.pair];
    const Contact& ca = c[pr.a];
    const Contact& cb = c[pr.b];
    ResolvedPose rpose;
    double standoff = 0;
    const double width = (ca.position - cb.position).norm();
    const double opening = p.poses.open_to_max ? gripper.max_opening_m
                                               : std::min(gripper.max_opening_m, width + 2 * p.poses.opening_margin_m);
    std::optional<GripperSamples> own, own_shifted;
    const GripperSamples* used = nullptr;  // the samples of the winning depth
    {
      StageTimer::Scope s(timer, "poses");
      ++out.pairs_resolved;
      // Eq 109 over the half circle, and over the finger depths: the best free sum wins,
      // ties to the earlier depth in the list.
      if (!p.poses.open_to_max) own.emplace(sampleGripper(gripper, opening, h));
      const GripperSamples& base = own ? *own : max_open;
      for (size_t k = 0; k < ex.standoffs_m.size(); ++k) {
        const double d = ex.standoffs_m[k];
        const GripperSamples* samples = &base;
        std::optional<GripperSamples> mine;
        if (d != 0.0 && !own) {
          if (shifted_max.size() != ex.standoffs_m.size()) {
            shifted_max.clear();
            for (double dd : ex.standoffs_m) shifted_max.push_back(shifted(max_open, dd));
          }
          samples = &shifted_max[k];
        } else if (d != 0.0) {
          mine.emplace(shifted(base, d));
          samples = &*mine;
        }
        const ResolvedPose cand = resolve(*samples, !own, ca.position, cb.position);
        if (cand.found && (!rpose.found || cand.sum_value > rpose.sum_value)) {
          rpose = cand;
          standoff = d;
          if (mine) {
            own_shifted = std::move(mine);
            used = &*own_shifted;
          } else {
            used = samples;
          }
        }
      }
    }
    if (!rpose.found) {
      remove("eq108", best_candidate);
      continue;
    }
    ++out.collision_free;
    Grasp g;
    g.evaluator = p.evaluator;
    // The gripper moved by the standoff along its approach: the TCP moves with it.
    g.T_W_tcp = rpose.T_W_tcp * Eigen::Translation3d(0, 0, standoff);
    g.standoff_m = standoff;
    g.width_m = width;
    g.opening_m = opening;
    g.contact[0] = ca.position;
    g.contact[1] = cb.position;
    g.normal[0] = ca.normal;
    g.normal[1] = cb.normal;
    g.contact_index[0] = pr.a;
    g.contact_index[1] = pr.b;
    if (p.evaluator == Evaluator::Probabilistic) g.p_fc = pr.p_fc;
    g.clearance_m = rpose.clearance_m;
    g.tsdf_sum = rpose.sum_value;
    g.checks.hand_free = true;
    g.approach_distance_m = ex.approach_distance_m;
    g.score = p.evaluator == Evaluator::Cluster ? clusterQuality(c, pairs, g.T_W_tcp, p.cluster) : rp.key;
    if (lazy) {
      // An accepted grasp within the NMS thresholds that g cannot outrank (lower score, or
      // equal score and lower eq 109 sum; the checks do not move the pose): g would be
      // suppressed if feasible and listed after every feasible grasp if not.
      const auto dup = similarFeasible(g);
      if (dup != found.end() && (g.score < dup->score || (g.score == dup->score && g.tsdf_sum < dup->tsdf_sum))) {
        ++out.suppressed;
        skipped.push_back(std::move(g));
        continue;
      }
    }
    check(g, used, best_candidate);
    // Diversity: two feasible grasps within the NMS thresholds are one grasp; the better
    // ranked one stays.
    if (g.feasible && nms) {
      const auto dup = similarFeasible(g);
      if (dup != found.end()) {
        ++out.suppressed;
        if (rankedBefore(g, *dup)) *dup = std::move(g);
        continue;
      }
    }
    if (g.feasible) ++feasible;
    found.push_back(std::move(g));
  }
  // A replacement above may have moved a kept grasp next to another: greedy pass.
  auto suppress = [&]() {
    std::sort(found.begin(), found.end(), rankedBefore);
    if (!nms) return;
    std::vector<Grasp> kept;
    for (Grasp& g : found) {
      const bool dup = g.feasible && std::any_of(kept.begin(), kept.end(),
                                                 [&](const Grasp& k) { return k.feasible && similar(k, g, ex); });
      if (dup)
        ++out.suppressed;
      else
        kept.push_back(std::move(g));
    }
    found = std::move(kept);
  };
  suppress();
  const size_t n_feasible =
      static_cast<size_t>(std::count_if(found.begin(), found.end(), [](const Grasp& g) { return g.feasible; }));
  if (n_feasible < static_cast<size_t>(p.max_grasps) && !skipped.empty()) {
    // Room for infeasible grasps: the skipped candidates that fail a check are listed as
    // the eager evaluation lists them (a feasible one was suppressed there). They compete
    // with the infeasible grasps already found for the room left, in rank order, so they
    // are checked best first until the room is full and the next candidate ranks strictly
    // below the last one listed (by score and eq 109 sum: the checks may swap the
    // fingers, which changes only the contact-index tie-break); the rest would be cut.
    const size_t room = static_cast<size_t>(p.max_grasps) - n_feasible;
    std::sort(skipped.begin(), skipped.end(), rankedBefore);
    const size_t n_found = found.size();
    found.reserve(n_found + skipped.size());  // `last` points into it
    size_t listed = 0, f = n_feasible;
    const Grasp* last = nullptr;  // the last infeasible grasp listed
    auto strictlyBelow = [](const Grasp& x, const Grasp& y) {
      return x.score != y.score ? x.score < y.score : x.tsdf_sum < y.tsdf_sum;
    };
    for (Grasp& g : skipped) {
      // The infeasible grasps found that rank before g take their places first.
      for (; f < n_found && rankedBefore(found[f], g); ++f) {
        ++listed;
        last = &found[f];
      }
      if (listed >= room && last && strictlyBelow(g, *last)) break;
      check(g, nullptr, false);
      if (!g.feasible) {
        --out.suppressed;
        found.push_back(std::move(g));
        ++listed;
        last = &found.back();
      }
    }
    std::sort(found.begin(), found.end(), rankedBefore);
  }
  if (found.size() > static_cast<size_t>(p.max_grasps)) found.resize(static_cast<size_t>(p.max_grasps));
  out.grasps = std::move(found);
  return out;
}

}  // namespace probgrasp::grasp
