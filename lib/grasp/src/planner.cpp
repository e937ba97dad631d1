// The grasp planner (planner.hpp): contacts -> pairs -> pose resolution -> reachability.
#include "probgrasp/grasp/planner.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "contact_crossings.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/incremental_sort.hpp"
#include "probgrasp/robot/kinematics.hpp"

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
    case Evaluator::Probabilistic: return pr.p_fc;
    case Evaluator::AntipodalEnergy: return energyScore(c[pr.a], c[pr.b], p.energy);
    case Evaluator::Cluster: return pairScore(c[pr.a], c[pr.b]);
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
    g.q = ik.q;
    if (flip) {
      g.T_W_tcp = T;
      std::swap(g.contact[0], g.contact[1]);
      std::swap(g.normal[0], g.normal[1]);
      std::swap(g.contact_index[0], g.contact_index[1]);
    }
    if (reach.map) {
      std::vector<std::uint32_t> idx;
      std::vector<float> dist;
      reach.map->knn(ik.q, 1, idx, dist);
      g.configuration_valid = idx.empty() || dist[0] > reach.map_min_distance_rad;
    } else {
      g.configuration_valid = !robot::configurationInvalid(m, reach.validity, ik.q);
    }
    if (g.configuration_valid) return;
  }
}

// The samples depend only on the boxes, the opening and the spacing; a replay plans every
// step with the same gripper and volume, so the last set is kept per thread (about 0.4 ms
// per call for the Panda hand at 3.75 mm).
bool sameBoxes(const std::vector<GripperBox>& a, const std::vector<GripperBox>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].finger != b[i].finger || a[i].size_m != b[i].size_m || !(a[i].T_tcp_box.matrix() == b[i].T_tcp_box.matrix()))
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

}  // namespace

GraspResult planGrasps(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Eigen::AlignedBox3d& box,
                       const GripperModel& gripper, const stats::FcLut& lut, const GraspParams& p,
                       const Reachability* reach, StageTimer* timer) {
  if (box.isEmpty() || (box.sizes().array() <= 0).any()) throwUsageError("--bbox", "the target box is empty");
  if (p.max_grasps < 1) throwUsageError("--top", "must be >= 1");
  if (p.max_pairs_resolved < 1) throwUsageError("max_pairs_resolved", "must be >= 1");
  if (reach && !reach->robot) throwUsageError("--robot", "reachability without a robot model");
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
  // Rejecting points carried from pair to pair (same samples at the maximum opening).
  PoseHints hints;
  // The low-weight gate defaults to the extraction's reliability threshold in weight units
  // (1/sigma_thr^2 for proposed / sensor-model, W_thr otherwise; PoseParams::min_weight).
  PoseParams poses = p.poses;
  if (poses.min_weight < 0) {
    const double w = detail::ThresholdRule::of(fp, true).w_min;
    poses.min_weight = std::isfinite(w) && w > 0 ? w : 0.0;
  }
  out.pose_min_weight = std::max(0.0, poses.min_weight);
  auto resolve = [&](const GripperSamples& samples, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if (use_grid && !grid) grid.emplace(vol, region, poses);
    return grid ? resolvePose(*grid, samples, a, b, poses, hints) : resolvePose(vol, samples, a, b, poses, hints);
  };
  int feasible = 0;
  // Resolution order: key descending, then pair index (pairs come sorted by (a, b)), i.e.
  // a stable sort by key. The loop stops after max_grasps feasible grasps, so only the
  // front is sorted, on demand.
  auto before = [](const RankedPair& x, const RankedPair& y) {
    return x.key != y.key ? x.key > y.key : x.pair < y.pair;
  };
  IncrementalSort<RankedPair, decltype(before)> ranked(std::move(order), before);
  for (size_t next = 0; next < ranked.size(); ++next) {
    if (feasible >= p.max_grasps || out.pairs_resolved >= static_cast<size_t>(p.max_pairs_resolved)) break;
    RankedPair rp;
    {
      StageTimer::Scope s(timer, "ranking");
      rp = ranked.at(next);
    }
    const ContactPair& pr = pairs[rp.pair];
    const Contact& ca = c[pr.a];
    const Contact& cb = c[pr.b];
    ResolvedPose rpose;
    {
      StageTimer::Scope s(timer, "poses");
      ++out.pairs_resolved;
      if (p.poses.open_to_max) {
        rpose = resolve(max_open, ca.position, cb.position);
      } else {
        const double width = (ca.position - cb.position).norm();
        const double opening = std::min(gripper.max_opening_m, width + 2 * p.poses.opening_margin_m);
        rpose = resolve(sampleGripper(gripper, opening, h), ca.position, cb.position);
      }
    }
    if (!rpose.found) continue;
    ++out.collision_free;
    Grasp g;
    g.T_W_tcp = rpose.T_W_tcp;
    g.width_m = (ca.position - cb.position).norm();
    g.contact[0] = ca.position;
    g.contact[1] = cb.position;
    g.normal[0] = ca.normal;
    g.normal[1] = cb.normal;
    g.contact_index[0] = pr.a;
    g.contact_index[1] = pr.b;
    g.p_fc = pr.p_fc;
    g.clearance_m = rpose.clearance_m;
    g.tsdf_sum = rpose.sum_value;
    g.collision_free = true;
    g.score = p.evaluator == Evaluator::Cluster ? clusterQuality(c, pairs, g.T_W_tcp, p.cluster) : rp.key;
    if (reach) {
      StageTimer::Scope s(timer, "ik");
      checkReachability(*reach, g, gripper);
      g.feasible = g.ik_ok && g.configuration_valid;
      if (g.feasible) ++out.reachable;
    } else {
      g.feasible = true;
    }
    if (g.feasible) ++feasible;
    found.push_back(std::move(g));
  }
  std::sort(found.begin(), found.end(), rankedBefore);
  if (found.size() > static_cast<size_t>(p.max_grasps)) found.resize(static_cast<size_t>(p.max_grasps));
  out.grasps = std::move(found);
  return out;
}

}  // namespace probgrasp::grasp
