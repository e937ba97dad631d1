// Redundancy resolution in the TSDF (thesis 5.3, eq 108-109, THESIS-NOTES note 17);
// the conventions are those of pose_resolution.hpp.
#include "probgrasp/grasp/pose_resolution.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>

#include "pose_eq18.hpp"
#include "pose_resolution_tuning.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::grasp {

namespace tuning {
namespace {
std::atomic<unsigned> g_tuning{0x1e};  // the default PoseTuning's bits

unsigned bitsOf(const PoseTuning& t) {
  return unsigned(t.exhaustive) | unsigned(t.axis_rejection) << 1 | unsigned(t.probe_order) << 2 |
         unsigned(t.hints) << 3 | unsigned(t.brick_skipping) << 4;
}
}  // namespace

PoseTuning poseTuning() {
  const unsigned b = g_tuning.load(std::memory_order_relaxed);
  return {(b & 1) != 0, (b & 2) != 0, (b & 4) != 0, (b & 8) != 0, (b & 16) != 0};
}
ScopedPoseTuning::ScopedPoseTuning(const PoseTuning& t) : previous_(poseTuning()) { g_tuning.store(bitsOf(t)); }
ScopedPoseTuning::~ScopedPoseTuning() { g_tuning.store(bitsOf(previous_)); }
}  // namespace tuning

namespace {

using detail::GridPose;
using detail::VoxelReader;
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint32_t kNoPoint = std::numeric_limits<std::uint32_t>::max();

// Eq 109's sum in fixed point: a value v adds the deficit round((1 - v) 2^40) (exact for
// every float v >= 2^-17; v = 1, free space, adds exactly 0), and sum = n - deficit / 2^40.
// Integer addition: the order of the points does not matter, and a pose cut short, a
// skipped brick of ones or a second reading order give the same deficit.
constexpr double kUnitsPerOne = 1099511627776.0;  // 2^40
constexpr std::int64_t kNoLimit = std::numeric_limits<std::int64_t>::max();
inline std::int64_t deficitOf(float v) {
  return static_cast<std::int64_t>((1.0 - static_cast<double>(v)) * kUnitsPerOne + 0.5);
}
inline double sumOf(size_t n, std::int64_t deficit) {
  return static_cast<double>(static_cast<std::int64_t>(n) * static_cast<std::int64_t>(kUnitsPerOne) - deficit) /
         kUnitsPerOne;
}

// One pose scanned point by point: the running minimum and deficit. take() records a value
// and says whether the scan stops: a value <= 0 (eq 108 collision; when `stop_at_collision`)
// or a deficit that reaches `limit` (the pose can no longer have a strictly larger sum than
// the best so far).
struct PoseScan {
  std::int64_t limit = kNoLimit;
  bool stop_at_collision = true;
  float mn = std::numeric_limits<float>::infinity();
  std::int64_t deficit = 0;
  bool collided = false, cut = false;
  std::uint32_t killer = kNoPoint;  ///< the point that rejected the pose
  bool take(float v, std::uint32_t i) {
    if (v < mn) {
      mn = v;
      if (mn <= 0.0f && !collided) {
        collided = true;
        killer = i;
        if (stop_at_collision) return true;
      }
    }
    if (v != 1.0f && !collided) {  // a colliding pose has no eq 109 sum
      deficit += deficitOf(v);
      if (deficit >= limit) {
        cut = true;
        return true;
      }
    }
    return false;
  }
  bool complete() const { return !collided && !cut; }
};

// Reads points order[0..n) (or 0..n without an order) into the scan.
template <typename Reader>
void scanPoints(const Reader& reader, const GripperSamples& s, const GridPose& g,
                const std::vector<std::uint32_t>& order, PoseScan& scan) {
  const size_t n = s.points_tcp.size();
  for (size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order.empty() ? static_cast<std::uint32_t>(k) : order[k];
    if (scan.take(reader.value(g(s.points_tcp[i])), i)) return;
  }
}

// The same brick by brick against a PoseValueGrid. Every brick is probed first at one point
// (a value <= 0 is an eq 108 collision wherever it is found: most poses of a pair collide,
// and are rejected so without reading the surface bricks in front of the probe or testing
// any brick's box); a brick whose voxels all read 1 probes 1, so the first probe <= 0 is
// the one among the bricks read below. Then a brick whose box maps into voxels that all
// read 1 is not read (each of its points would add nothing and lower no minimum below 1),
// nor a group of bricks whose box does; the others are read in full.
void scanBricks(const PoseValueGrid& grid, const GripperSamples& s, const GridPose& g, PoseScan& scan) {
  auto probe = [&](std::uint32_t b) {
    const GripperSamples::Brick& br = s.bricks[b];
    const std::uint32_t i = s.brick_points[br.begin + (br.end - br.begin) / 2];
    const float v = grid.value(g(s.points_tcp[i]));
    if (v <= 0.0f) scan.take(v, i);
    return v <= 0.0f;
  };
  if (s.groups.empty()) {
    for (std::uint32_t b = 0; b < s.bricks.size(); ++b)
      if (probe(b)) return;
  }
  for (const GripperSamples::BrickGroup& gr : s.groups)
    for (std::uint32_t b = gr.begin; b < gr.end; ++b)
      if (probe(b)) return;
  const Eigen::Matrix3d absA = g.A.cwiseAbs();
  // A point's grid coordinate A p + b lies within |A| half of the box centre's; the margin
  // covers the rounding of either computation (far below a voxel).
  constexpr double kMargin = 1e-6;
  auto allOne = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
    const Eigen::Vector3d c = g(centre);
    const Eigen::Vector3d e = (absA * half).array() + kMargin;
    return grid.allOne((c - e).array().floor().cast<int>(), (c + e).array().floor().cast<int>());
  };
  bool skipped = false;
  auto read = [&](std::uint32_t b) {  // true: the scan stops
    if (allOne(s.bricks[b].centre, s.bricks[b].half)) {
      skipped = true;
      return false;
    }
    const GripperSamples::Brick& br = s.bricks[b];
    for (std::uint32_t k = br.begin; k < br.end; ++k) {
      const std::uint32_t i = s.brick_points[k];
      if (scan.take(grid.value(g(s.points_tcp[i])), i)) return true;
    }
    return false;
  };
  if (s.groups.empty()) {
    for (std::uint32_t b = 0; b < s.bricks.size(); ++b)
      if (read(b)) return;
  }
  for (const GripperSamples::BrickGroup& gr : s.groups) {
    if (allOne(gr.centre, gr.half)) {
      skipped = true;
      continue;
    }
    for (std::uint32_t b = gr.begin; b < gr.end; ++b)
      if (read(b)) return;
  }
  if (skipped) scan.mn = std::min(scan.mn, 1.0f);
}

// Exact rejection of the whole half circle: a sample point whose grid positions under all
// the poses fall into one voxel reads the same value in every pose (the reader depends
// only on the voxel), so if that value is <= 0 no pose is free (eq 108). Points on the
// closing axis are fixed by the rotation about it; points near it usually stay in their
// voxel.
template <typename Reader>
bool axisRejects(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& s,
                 const std::vector<Eigen::Isometry3d>& poses) {
  if (s.near_axis.empty() || poses.empty()) return false;
  std::vector<GridPose> g;
  g.reserve(poses.size());
  for (const Eigen::Isometry3d& T : poses) g.emplace_back(vol, T);
  for (const std::uint32_t i : s.near_axis) {
    const Eigen::Vector3d g0 = g[0](s.points_tcp[i]);
    const Eigen::Vector3d f0 = g0.array().floor();
    bool common = true;
    for (size_t k = 1; k < g.size() && common; ++k)
      common = (Eigen::Vector3d(g[k](s.points_tcp[i]).array().floor()) == f0);
    if (common && reader.value(g0) <= 0.0f) return true;
  }
  return false;
}

// Eq 108-109 over the half circle. The poses are visited closest to straight down first
// (then smaller k), so a later pose wins only with a strictly smaller deficit: a pose stops
// as soon as its deficit reaches the best one's, and nothing beats a pose of deficit 0.
template <typename Reader>
ResolvedPose resolveWith(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& samples,
                         const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const PoseParams& p,
                         std::vector<std::uint32_t>& hints) {
  const tuning::PoseTuning tune = tuning::poseTuning();
  ResolvedPose out;
  const std::vector<Eigen::Isometry3d> poses = approachPoses(p1, p2, p);
  if (!tune.exhaustive && tune.axis_rejection && axisRejects(vol, reader, samples, poses)) {
    out.poses_tested = static_cast<int>(poses.size());  // every pose rejected by one point
    out.rejected_on_axis = true;
    return out;
  }
  std::vector<int> order(poses.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  auto tilt = [&](int k) { return std::abs(static_cast<double>(k) * p.angle_step_rad - kPi / 2); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return tilt(a) < tilt(b) - 1e-12; });
  constexpr size_t kMaxHints = 4;
  const bool bounded = !tune.exhaustive, use_hints = bounded && tune.hints;
  static const std::vector<std::uint32_t> kOwnOrder;
  const std::vector<std::uint32_t>& probe = bounded && tune.probe_order ? samples.probe_order : kOwnOrder;
  const bool bricks = bounded && tune.brick_skipping && !samples.bricks.empty();
  std::int64_t best = kNoLimit;
  for (const int k : order) {
    if (bounded && out.found && best == 0) break;  // all ones: unbeatable
    const GridPose g(vol, poses[static_cast<size_t>(k)]);
    ++out.poses_tested;
    // Points that rejected recent poses (neighbouring approaches, 10 deg apart, and nearby
    // pairs usually collide at the same point): read first, most recent first.
    if (use_hints && std::any_of(hints.begin(), hints.end(), [&](std::uint32_t i) {
          return i < samples.points_tcp.size() && reader.value(g(samples.points_tcp[i])) <= 0.0f;
        }))
      continue;
    PoseScan scan;
    if (bounded) scan.limit = best;
    if constexpr (std::is_same_v<Reader, PoseValueGrid>) {
      if (bricks)
        scanBricks(reader, samples, g, scan);
      else
        scanPoints(reader, samples, g, probe, scan);
    } else {
      scanPoints(reader, samples, g, probe, scan);
    }
    if (use_hints && scan.killer != kNoPoint) {
      hints.insert(hints.begin(), scan.killer);
      if (hints.size() > kMaxHints) hints.pop_back();
    }
    if (!scan.complete() || samples.points_tcp.empty()) continue;  // eq 108 collision, or cannot win
    ++out.poses_free;
    if (scan.deficit < best) {
      best = scan.deficit;
      out.found = true;
      out.T_W_tcp = poses[static_cast<size_t>(k)];
      out.min_value = static_cast<double>(scan.mn);
      out.sum_value = sumOf(samples.points_tcp.size(), scan.deficit);
      out.approach_angle_rad = static_cast<double>(k) * p.angle_step_rad;
    }
  }
  out.clearance_m = out.min_value * vol.truncation();
  return out;
}

template <typename Reader>
PoseValue evaluateWith(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& s,
                       const Eigen::Isometry3d& T_W_tcp) {
  PoseScan scan;
  scan.stop_at_collision = false;
  scanPoints(reader, s, GridPose(vol, T_W_tcp), {}, scan);
  PoseValue v;
  if (s.points_tcp.empty()) return v;
  v.min_value = static_cast<double>(scan.mn);
  if (!scan.collided) v.sum_value = sumOf(s.points_tcp.size(), scan.deficit);
  return v;
}

bool sameRule(const PoseParams& a, const PoseParams& b) {
  return a.outside_is_occupied == b.outside_is_occupied && a.min_weight == b.min_weight &&
         a.low_weight == b.low_weight && a.max_occupied_probability == b.max_occupied_probability;
}

}  // namespace

std::vector<Eigen::Isometry3d> approachPoses(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                             const PoseParams& p) {
  if (!(p.angle_step_rad > 0.0) || p.angle_step_rad > kPi) throwUsageError("angle_step_rad", "must be in (0, pi]");
  std::vector<Eigen::Isometry3d> out;
  const Eigen::Vector3d axis = p1 - p2;
  if (!(axis.norm() > 0.0)) return out;
  const Eigen::Vector3d y = axis.normalized();
  // `up` made orthogonal to the closing axis; an axis (nearly) parallel to up leaves no
  // upper half circle to choose from.
  Eigen::Vector3d u = p.up - p.up.dot(y) * y;
  if (u.norm() < 1e-6 * std::max(1.0, p.up.norm())) return out;
  u.normalize();
  const Eigen::Vector3d h = y.cross(u);
  const int steps = static_cast<int>(std::lround(kPi / p.angle_step_rad));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = 0.5 * (p1 + p2);
  for (int k = 0; k <= steps; ++k) {
    const double phi = k * p.angle_step_rad;
    const Eigen::Vector3d z = std::cos(phi) * h - std::sin(phi) * u;
    T.linear().col(0) = y.cross(z);
    T.linear().col(1) = y;
    T.linear().col(2) = z;
    out.push_back(T);
  }
  return out;
}

PoseResolver::PoseResolver(const fusion::TsdfVolume& vol, const GripperSamples& samples, const PoseParams& p)
    : vol_(&vol), grid_(nullptr), samples_(&samples), params_(p) {
  (void)detail::Gate(p);  // validates the eq 18 rule's fields
  // The deficit of a pose (< 2^40 per point: only values > 0 are summed) must fit 63 bits.
  if (samples.points_tcp.size() >= (size_t{1} << 22)) throwUsageError("samples", "more than 2^22 gripper points");
}

PoseResolver::PoseResolver(const PoseValueGrid& grid, const GripperSamples& samples, const PoseParams& p)
    : PoseResolver(grid.volume(), samples, p) {
  if (!sameRule(p, grid.params()))
    throwUsageError("min_weight",
                    "the pose parameters' eq 18 rule (min_weight, low_weight, max_occupied_probability, "
                    "outside_is_occupied) differs from the value grid's");
  grid_ = &grid;
}

ResolvedPose PoseResolver::resolve(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  if (grid_) return resolveWith(*vol_, *grid_, *samples_, p1, p2, params_, hints_);
  return resolveWith(*vol_, VoxelReader(*vol_, params_), *samples_, p1, p2, params_, hints_);
}

PoseValue PoseResolver::evaluate(const Eigen::Isometry3d& T_W_tcp) const {
  if (grid_) return evaluateWith(*vol_, *grid_, *samples_, T_W_tcp);
  return evaluateWith(*vol_, VoxelReader(*vol_, params_), *samples_, T_W_tcp);
}

namespace {
template <typename Reader>
double minValueWith(const fusion::TsdfVolume& vol, const Reader& reader, const std::vector<Eigen::Vector3d>& pts,
                    const Eigen::Isometry3d& T_W_tcp, bool unknown_free, const Eigen::AlignedBox3d* ignore) {
  const GridPose g(vol, T_W_tcp);
  const Eigen::Vector3i dims = vol.voxelDims();
  // Never observed: outside the grid, an unallocated block, or W = 0 (only looked up for
  // the rare values <= 0).
  auto unknown = [&](const Eigen::Vector3d& v) {
    const Eigen::Vector3i i(static_cast<int>(std::floor(v.x())), static_cast<int>(std::floor(v.y())),
                            static_cast<int>(std::floor(v.z())));
    if ((i.array() < 0).any() || (i.array() >= dims.array()).any()) return true;
    const Eigen::Vector3i bc = i / fusion::kBlockSide;
    const int32_t id = vol.blockId(bc);
    if (id < 0) return true;
    const Eigen::Vector3i l = i - bc * fusion::kBlockSide;
    return !(vol.channel(id, 1)[fusion::voxelOffset(l.x(), l.y(), l.z())] > 0.0f);
  };
  double mn = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : pts) {
    if (ignore && ignore->contains(T_W_tcp * q)) continue;
    const Eigen::Vector3d v = g(q);
    const double x = reader.value(v);
    if (x <= 0.0 && unknown_free && unknown(v)) continue;
    mn = std::min(mn, x);
    if (mn <= 0.0) break;
  }
  return mn;
}
}  // namespace

double minValueOf(const PoseValueGrid& grid, const std::vector<Eigen::Vector3d>& points_tcp,
                  const Eigen::Isometry3d& T_W_tcp, bool unknown_free, const Eigen::AlignedBox3d* ignore) {
  return minValueWith(grid.volume(), grid, points_tcp, T_W_tcp, unknown_free, ignore);
}
double minValueOf(const fusion::TsdfVolume& vol, const PoseParams& p, const std::vector<Eigen::Vector3d>& points_tcp,
                  const Eigen::Isometry3d& T_W_tcp, bool unknown_free, const Eigen::AlignedBox3d* ignore) {
  return minValueWith(vol, VoxelReader(vol, p), points_tcp, T_W_tcp, unknown_free, ignore);
}

}  // namespace probgrasp::grasp
