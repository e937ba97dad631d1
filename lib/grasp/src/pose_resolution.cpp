// Redundancy resolution in the TSDF (thesis 5.3, eq 108-109, THESIS-NOTES note 17);
// the conventions are those of pose_resolution.hpp.
#include "probgrasp/grasp/pose_resolution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/exact_ones.hpp"

namespace probgrasp::grasp {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint32_t kNoPoint = std::numeric_limits<std::uint32_t>::max();

// The PoseParams low-weight gate as the readers use it (min_weight negative: not resolved,
// literal).
struct Gate {
  float min_weight = 0;
  PoseParams::LowWeightRule rule = PoseParams::LowWeightRule::Free;
  double max_occupied = 0.5;
  explicit Gate(const PoseParams& p)
      : min_weight(p.min_weight > 0 ? static_cast<float>(p.min_weight) : 0.0f),
        rule(p.low_weight),
        max_occupied(p.max_occupied_probability) {
    if (!(max_occupied > 0.0 && max_occupied < 1.0)) throwUsageError("max_occupied_probability", "must lie in (0, 1)");
  }
  /// P(occupied) = P(d < 0) for d ~ N(mu, 1/W) = Phi(-mu sqrt(W)) = erfc(mu sqrt(W / 2)) / 2.
  bool probablyFree(float mu, float W) const { return 0.5 * std::erfc(mu * std::sqrt(0.5 * W)) < max_occupied; }
};

// Eq 18 value of a voxel: known-free (NaN) -> +1, never observed (W = 0) -> 0 (occupied),
// measured below the reliability gate -> by the LowWeightRule, else mu.
inline float eq18Value(float mu, float W, const Gate& g) {
  if (std::isnan(mu)) return 1.0f;
  if (!(W > 0.0f)) return 0.0f;
  if (!(W < g.min_weight)) return mu;
  switch (g.rule) {
    case PoseParams::LowWeightRule::Free:
      return 1.0f;
    case PoseParams::LowWeightRule::MeanSign:
      return mu > 0.0f ? 1.0f : mu;
    case PoseParams::LowWeightRule::Probability:
      return g.probablyFree(mu, W) ? 1.0f : mu;
  }
  return mu;
}

// Eq 18 values of voxels [x0, x1) of one row (mu, W indexed like out) into out, and the
// row's tiles (kTile voxels along x) marked busy where a value is not 1. Four voxels per
// SSE2 instruction where available: the same selections as eq18Value, so the same floats.
void eq18Row(const float* mu, const float* W, const Gate& g, int x0, int x1, float* out, std::uint8_t* busy) {
  constexpr int T = PoseValueGrid::kTile;
  int x = x0;
#if defined(__SSE2__)
  // The vector path knows the Free rule only (and the literal rule, min_weight 0).
  const __m128 one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps(), gate = _mm_set1_ps(g.min_weight);
  for (; (g.rule == PoseParams::LowWeightRule::Free || g.min_weight == 0.0f) && x + 4 <= x1; x += 4) {
    const __m128 m = _mm_loadu_ps(mu + x), w = _mm_loadu_ps(W + x);
    const __m128 nan = _mm_cmpunord_ps(m, m);
    const __m128 measured = _mm_cmpgt_ps(w, zero);  // false for NaN W
    const __m128 low = _mm_cmplt_ps(w, gate);
    // measured ? (low ? 1 : mu) : 0, then NaN mu -> 1
    __m128 v = _mm_or_ps(_mm_and_ps(low, one), _mm_andnot_ps(low, m));
    v = _mm_and_ps(measured, v);
    v = _mm_or_ps(_mm_and_ps(nan, one), _mm_andnot_ps(nan, v));
    _mm_storeu_ps(out + x, v);
    const int not_one = _mm_movemask_ps(_mm_cmpneq_ps(v, one));
    for (int k = 0; k < 4; ++k) busy[(x + k) / T] |= static_cast<std::uint8_t>((not_one >> k) & 1);
  }
#endif
  for (; x < x1; ++x) {
    const float v = eq18Value(mu[x], W[x], g);
    out[x] = v;
    busy[x / T] |= static_cast<std::uint8_t>(v != 1.0f);
  }
}

// Eq 18 look-up of one voxel: measured -> mu, known-free -> +1, unknown / unallocated /
// outside -> 0 (occupied: the pose fails, note 17), or +1 outside when the caller says so.
// Written against the block table directly: this is the planner's innermost loop.
class VoxelReader {
 public:
  VoxelReader(const fusion::TsdfVolume& vol, const PoseParams& p)
      : vol_(vol), dims_(vol.voxelDims()), outside_(p.outside_is_occupied ? 0.0f : 1.0f), gate_(p) {}

  float value(const Eigen::Vector3d& g) const {  // g = grid coordinates (voxel units)
    const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
              k = static_cast<int>(std::floor(g.z()));
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) return outside_;
    const int bx = i / fusion::kBlockSide, by = j / fusion::kBlockSide, bz = k / fusion::kBlockSide;
    const int32_t id = vol_.blockId(Eigen::Vector3i(bx, by, bz));
    if (id < 0) return 0.0f;
    const int off =
        fusion::voxelOffset(i - bx * fusion::kBlockSide, j - by * fusion::kBlockSide, k - bz * fusion::kBlockSide);
    return eq18Value(vol_.channel(id, 0)[off], vol_.channel(id, 1)[off], gate_);
  }

 private:
  const fusion::TsdfVolume& vol_;
  Eigen::Vector3i dims_;
  float outside_;
  Gate gate_;
};

// A pose in grid coordinates: a sample p maps to A p + b (A = R / h, b = (t - origin) / h).
struct GridPose {
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
  GridPose(const fusion::TsdfVolume& vol, const Eigen::Isometry3d& T_W_tcp) {
    const double inv_h = 1.0 / vol.voxelSize();  // the same products in every reader
    A = T_W_tcp.linear() * inv_h;
    b = (T_W_tcp.translation() - vol.origin()) * inv_h;
  }
};

// Min and sum over the samples in their order (the reference: evaluatePose and the
// exhaustive search); with `stop_at_collision` it returns as soon as a value is <= 0 (the
// pose is then rejected by eq 108 and its sum is not needed).
template <typename Reader>
void poseValues(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& s,
                const Eigen::Isometry3d& T_W_tcp, bool stop_at_collision, double* min_value, double* sum_value) {
  const GridPose g(vol, T_W_tcp);
  const Eigen::Matrix3d& A = g.A;
  const Eigen::Vector3d& b = g.b;
  double mn = std::numeric_limits<double>::infinity(), sum = 0.0;
  const size_t n = s.points_tcp.size();
  for (size_t i = 0; i < n; ++i) {
    const double v = reader.value(A * s.points_tcp[i] + b);
    sum += v;
    if (v < mn) {
      mn = v;
      if (stop_at_collision && mn <= 0.0) break;
    }
  }
  *min_value = n == 0 ? 0.0 : mn;
  *sum_value = sum;
}

// One pose of the bounded search. Reads the points in `order` (probe order: fingers, then
// the palm from its front face backwards, where the object is), keeping each value at its
// point's index in `buf`; stops at the first value <= 0 (eq 108 rejection, which does not
// depend on the order) or once the sum can no longer exceed `beat` (every value <= 1, so
// n - sum(1 - v over the points read) bounds it). A pose read in full is summed in the
// points' own order, so its sum is the reference's, bit for bit. `hints` (points that
// rejected earlier poses) are read first.
struct PoseScan {
  bool collided = false, complete = false;
  std::uint32_t killer = kNoPoint;  ///< the rejecting point of a collision found by the scan
  double min_value = 0, sum_value = 0;
};

// The running minimum and bound of a bounded scan. take() records point i's value and
// says whether the scan must stop: a value <= 0 (eq 108 collision, `r` marked), or a sum
// that can no longer exceed `beat` (every value <= 1: n - sum(1 - v) bounds it).
struct ScanBound {
  double dn, beat;
  float mn = std::numeric_limits<float>::infinity();
  double deficit = 0.0;
  bool take(float v, std::uint32_t i, PoseScan& r) {
    if (v < mn) {
      mn = v;
      if (mn <= 0.0f) {
        r.collided = true;
        r.killer = i;
        return true;
      }
    }
    if (v < 1.0f) {
      deficit += 1.0 - static_cast<double>(v);
      if (dn - deficit < beat) return true;  // cannot win: incomplete
    }
    return false;
  }
};

// The points that rejected earlier poses, read first: true when one of them reads <= 0.
template <typename Reader>
bool hintCollides(const Reader& reader, const GripperSamples& s, const GridPose& g,
                  const std::vector<std::uint32_t>& hints) {
  for (const std::uint32_t i : hints)
    if (i < s.points_tcp.size() && reader.value(g.A * s.points_tcp[i] + g.b) <= 0.0f) return true;
  return false;
}

template <typename Reader>
PoseScan scanPose(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& s,
                  const std::vector<std::uint32_t>& order, const Eigen::Isometry3d& T_W_tcp, double beat,
                  const std::vector<std::uint32_t>& hints, std::vector<float>& buf) {
  PoseScan r;
  const GridPose g(vol, T_W_tcp);
  const Eigen::Matrix3d& A = g.A;
  const Eigen::Vector3d& b = g.b;
  if (hintCollides(reader, s, g, hints)) {
    r.collided = true;
    return r;
  }
  const size_t n = s.points_tcp.size();
  ScanBound bound{static_cast<double>(n), beat};
  for (size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order.empty() ? static_cast<std::uint32_t>(k) : order[k];
    const float v = reader.value(A * s.points_tcp[i] + b);
    buf[i] = v;
    if (bound.take(v, i, r)) return r;
  }
  const float mn = bound.mn;
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) sum += static_cast<double>(buf[i]);
  r.complete = true;
  r.min_value = n == 0 ? 0.0 : static_cast<double>(mn);
  r.sum_value = sum;
  return r;
}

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

// The bounded scan of one pose brick by brick against a PoseValueGrid (same contract and
// results as scanPose): a brick whose box maps into voxels that all read 1 is not read.
// Its points would each read 1, which lowers neither the minimum nor the bound; a complete
// pose writes 1 for them and sums every point in its own order, as scanPose does.
PoseScan scanPoseBricks(const PoseValueGrid& grid, const GripperSamples& s, const Eigen::Isometry3d& T_W_tcp,
                        double beat, const std::vector<std::uint32_t>& hints, std::vector<float>& buf,
                        std::vector<std::uint32_t>& skipped) {
  PoseScan r;
  const GridPose g(grid.volume(), T_W_tcp);
  const Eigen::Matrix3d& A = g.A;
  const Eigen::Vector3d& b = g.b;
  const Eigen::Matrix3d absA = A.cwiseAbs();
  if (hintCollides(grid, s, g, hints)) {
    r.collided = true;
    return r;
  }
  const size_t n = s.points_tcp.size();
  // A point's grid coordinate A p + b lies within |A| half of the brick centre's; the
  // margin covers the rounding of either computation (far below a voxel).
  constexpr double kMargin = 1e-6;
  ScanBound bound{static_cast<double>(n), beat};
  skipped.clear();
  for (std::uint32_t j = 0; j < s.bricks.size(); ++j) {
    const GripperSamples::Brick& br = s.bricks[j];
    const Eigen::Vector3d c = A * br.centre + b;
    const Eigen::Vector3d e = (absA * br.half).array() + kMargin;
    const Eigen::Vector3i lo = (c - e).array().floor().cast<int>(), hi = (c + e).array().floor().cast<int>();
    if (grid.allOne(lo, hi)) {
      skipped.push_back(j);
      continue;
    }
    for (std::uint32_t k = br.begin; k < br.end; ++k) {
      const std::uint32_t i = s.brick_points[k];
      const float v = grid.value(A * s.points_tcp[i] + b);
      buf[i] = v;
      if (bound.take(v, i, r)) return r;
    }
  }
  float mn = bound.mn;
  for (const std::uint32_t j : skipped) {
    for (std::uint32_t k = s.bricks[j].begin; k < s.bricks[j].end; ++k) buf[s.brick_points[k]] = 1.0f;
    mn = std::min(mn, 1.0f);
  }
  // The sum in the points' order, bit for bit the sequential one; every value is > 0 here
  // and most are exactly 1 (free space), which addOnesSequentially adds a run at a time.
  double sum = 0.0;
  for (size_t i = 0; i < n;) {
    if (buf[i] != 1.0f) {
      sum += static_cast<double>(buf[i++]);
      continue;
    }
    size_t j = i + 1;
    while (j < n && buf[j] == 1.0f) ++j;
    sum = addOnesSequentially(sum, j - i);
    i = j;
  }
  r.complete = true;
  r.min_value = n == 0 ? 0.0 : static_cast<double>(mn);
  r.sum_value = sum;
  return r;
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

void evaluatePose(const fusion::TsdfVolume& vol, const GripperSamples& samples, const Eigen::Isometry3d& T_W_tcp,
                  const PoseParams& p, double* min_value, double* sum_value) {
  const VoxelReader reader(vol, p);
  poseValues(vol, reader, samples, T_W_tcp, false, min_value, sum_value);
}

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

namespace {

// Exact rejection of the whole half circle: a sample point whose grid positions under all
// the poses fall into one voxel reads the same value in every pose (the reader depends
// only on the voxel), so if that value is <= 0 no pose is free (eq 108). Points on the
// closing axis are fixed by the rotation about it; points near it usually stay in their
// voxel. The positions are computed exactly as poseValues computes them.
template <typename Reader>
bool axisRejects(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& s,
                 const std::vector<Eigen::Isometry3d>& poses) {
  if (s.near_axis.empty() || poses.empty()) return false;
  const double inv_h = 1.0 / vol.voxelSize();
  std::vector<Eigen::Matrix3d> A(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) A[k] = poses[k].linear() * inv_h;
  const Eigen::Vector3d b = (poses[0].translation() - vol.origin()) * inv_h;  // one TCP for all
  for (const std::uint32_t i : s.near_axis) {
    const Eigen::Vector3d g0 = A[0] * s.points_tcp[i] + b;
    const Eigen::Vector3d f0 = g0.array().floor();
    bool common = true;
    for (size_t k = 1; k < poses.size() && common; ++k)
      common = (Eigen::Vector3d((A[k] * s.points_tcp[i] + b).array().floor()) == f0);
    if (common && reader.value(g0) <= 0.0f) return true;
  }
  return false;
}

template <typename Reader>
ResolvedPose resolveWith(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& samples,
                         const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const PoseParams& p,
                         PoseHints* carry = nullptr) {
  ResolvedPose out;
  const std::vector<Eigen::Isometry3d> poses = approachPoses(p1, p2, p);
  if (!p.exhaustive && p.axis_rejection && axisRejects(vol, reader, samples, poses)) {
    // Every pose is rejected by the same point: counted as tested, none free.
    out.poses_tested = static_cast<int>(poses.size());
    out.rejected_on_axis = true;
    return out;
  }
  // Eq 109 with the tie-break "closest to straight down, then smaller k": visiting the poses
  // in that order, a later pose wins only with a strictly larger sum. So a pose may stop as
  // soon as its sum cannot exceed the best (bound: every value <= 1; a margin keeps
  // rounding from cutting a near-tie, which is then compared exactly), and nothing can beat
  // a pose that reads 1 at every point. The winner is the exhaustive search's.
  std::vector<int> order(poses.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  auto tilt = [&](int k) { return std::abs(static_cast<double>(k) * p.angle_step_rad - kPi / 2); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return tilt(a) < tilt(b) - 1e-12; });
  const double n = static_cast<double>(samples.points_tcp.size());
  const double margin = 1e-9 * std::max(1.0, n);
  if (p.exhaustive) {
    for (const int k : order) {
      double mn = 0, sum = 0;
      poseValues(vol, reader, samples, poses[static_cast<size_t>(k)], true, &mn, &sum);
      ++out.poses_tested;
      if (!(mn > 0.0)) continue;  // eq 108 collision
      ++out.poses_free;
      if (!out.found || sum > out.sum_value) {
        out.found = true;
        out.T_W_tcp = poses[static_cast<size_t>(k)];
        out.min_value = mn;
        out.sum_value = sum;
        out.approach_angle_rad = static_cast<double>(k) * p.angle_step_rad;
      }
    }
    out.clearance_m = out.min_value * vol.truncation();
    return out;
  }
  // Points that rejected earlier poses of this pair (neighbouring approaches, 10 deg apart,
  // usually collide at the same point): read first, most recent first.
  constexpr size_t kMaxHints = 4;
  std::vector<std::uint32_t> hints;
  if (carry && p.hints) hints = carry->points;
  static const std::vector<std::uint32_t> kNoOrder;
  const std::vector<std::uint32_t>& probe = p.probe_order ? samples.probe_order : kNoOrder;
  std::vector<float> buf(samples.points_tcp.size());
  std::vector<std::uint32_t> skipped;
  for (const int k : order) {
    if (out.found && out.sum_value >= n) break;  // all ones: unbeatable
    const double beat = out.found ? out.sum_value - margin : -std::numeric_limits<double>::infinity();
    const Eigen::Isometry3d& T = poses[static_cast<size_t>(k)];
    PoseScan r;
    if constexpr (std::is_same_v<Reader, PoseValueGrid>) {
      r = p.brick_skipping && !samples.bricks.empty() ? scanPoseBricks(reader, samples, T, beat, hints, buf, skipped)
                                                      : scanPose(vol, reader, samples, probe, T, beat, hints, buf);
    } else {
      r = scanPose(vol, reader, samples, probe, T, beat, hints, buf);
    }
    ++out.poses_tested;
    if (p.hints && r.killer != kNoPoint) {
      hints.insert(hints.begin(), r.killer);
      if (hints.size() > kMaxHints) hints.pop_back();
    }
    if (r.collided || !r.complete || !(r.min_value > 0.0)) continue;  // eq 108 collision, or cannot win
    ++out.poses_free;
    if (!out.found || r.sum_value > out.sum_value) {
      out.found = true;
      out.T_W_tcp = poses[static_cast<size_t>(k)];
      out.min_value = r.min_value;
      out.sum_value = r.sum_value;
      out.approach_angle_rad = static_cast<double>(k) * p.angle_step_rad;
    }
  }
  if (carry && p.hints) carry->points = hints;
  out.clearance_m = out.min_value * vol.truncation();
  return out;
}

}  // namespace

ResolvedPose resolvePose(const fusion::TsdfVolume& vol, const GripperModel& g, const GripperSamples& samples,
                         const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const PoseParams& p) {
  (void)g;  // the samples already hold the gripper at its pre-grasp opening
  return resolveWith(vol, VoxelReader(vol, p), samples, p1, p2, p);
}

PoseValueGrid::PoseValueGrid(const fusion::TsdfVolume& vol, const Eigen::AlignedBox3d& region, const PoseParams& p)
    : vol_(&vol), grid_dims_(vol.voxelDims()), outside_(p.outside_is_occupied ? 0.0f : 1.0f), gate_(p) {
  const Gate gate(p);
  Eigen::Vector3i hi;
  for (int a = 0; a < 3; ++a) {
    lo_[a] = std::clamp(static_cast<int>(std::floor((region.min()[a] - vol.origin()[a]) / vol.voxelSize())), 0,
                        grid_dims_[a]);
    hi[a] = std::clamp(static_cast<int>(std::ceil((region.max()[a] - vol.origin()[a]) / vol.voxelSize())), 0,
                       grid_dims_[a]);
  }
  dims_ = (hi - lo_).cwiseMax(0);
  values_.assign(static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z(), 0.0f);  // unallocated: unknown
  if (values_.empty()) return;
  // Tiles holding a value other than 1 (allOne's summed table); unallocated voxels read 0.
  tiles_ = (dims_ + Eigen::Vector3i::Constant(kTile - 1)) / kTile;
  const size_t tx = static_cast<size_t>(tiles_.x()), ty = static_cast<size_t>(tiles_.y());
  std::vector<std::uint8_t> busy(tx * ty * static_cast<size_t>(tiles_.z()), 0);
  auto tileOf = [&](int x, int y, int z) {  // grid-local voxel -> tile
    return static_cast<size_t>(x / kTile) + tx * (static_cast<size_t>(y / kTile) + ty * static_cast<size_t>(z / kTile));
  };
  // Block by block (one table look-up per block), a row of voxels at a time, the same eq 18
  // rule as VoxelReader.
  constexpr int B = fusion::kBlockSide;
  const Eigen::Vector3i b0 = lo_ / B, b1 = (hi - Eigen::Vector3i::Ones()) / B;
  for (int bz = b0.z(); bz <= b1.z(); ++bz)
    for (int by = b0.y(); by <= b1.y(); ++by)
      for (int bx = b0.x(); bx <= b1.x(); ++bx) {
        const int32_t id = vol.blockId(Eigen::Vector3i(bx, by, bz));
        const Eigen::Vector3i v0 = Eigen::Vector3i(bx, by, bz) * B;
        const Eigen::Vector3i l = v0.cwiseMax(lo_) - lo_, h = (v0 + Eigen::Vector3i::Constant(B)).cwiseMin(hi) - lo_;
        if (id < 0) {  // unknown: every tile it touches reads 0 somewhere
          for (int z = l.z() / kTile; z <= (h.z() - 1) / kTile; ++z)
            for (int y = l.y() / kTile; y <= (h.y() - 1) / kTile; ++y)
              for (int x = l.x() / kTile; x <= (h.x() - 1) / kTile; ++x)
                busy[tileOf(x * kTile, y * kTile, z * kTile)] = 1;
          continue;
        }
        const float* mu = vol.channel(id, 0);
        const float* W = vol.channel(id, 1);
        for (int z = l.z(); z < h.z(); ++z)
          for (int y = l.y(); y < h.y(); ++y) {
            // Block offset of voxel (lo_.x() + x, lo_.y() + y, lo_.z() + z) is off + x.
            const int off = fusion::voxelOffset(0, y + lo_.y() - v0.y(), z + lo_.z() - v0.z()) + lo_.x() - v0.x();
            float* row =
                values_.data() + static_cast<size_t>(dims_.x()) *
                                     (static_cast<size_t>(y) + static_cast<size_t>(dims_.y()) * static_cast<size_t>(z));
            std::uint8_t* brow = busy.data() + tileOf(0, y, z);
            eq18Row(mu + off, W + off, gate, l.x(), h.x(), row, brow);
          }
      }
  const size_t sx = tx + 1, sy = ty + 1;
  sat_.assign(sx * sy * static_cast<size_t>(tiles_.z() + 1), 0);
  for (size_t z = 1; z <= static_cast<size_t>(tiles_.z()); ++z)
    for (size_t y = 1; y <= ty; ++y)
      for (size_t x = 1; x <= tx; ++x)
        sat_[x + sx * (y + sy * z)] =
            busy[(x - 1) + tx * ((y - 1) + ty * (z - 1))] + sat_[(x - 1) + sx * (y + sy * z)] +
            sat_[x + sx * ((y - 1) + sy * z)] + sat_[x + sx * (y + sy * (z - 1))] -
            sat_[(x - 1) + sx * ((y - 1) + sy * z)] - sat_[(x - 1) + sx * (y + sy * (z - 1))] -
            sat_[x + sx * ((y - 1) + sy * (z - 1))] + sat_[(x - 1) + sx * ((y - 1) + sy * (z - 1))];
}

float PoseValueGrid::valueOutside(const Eigen::Vector3d& g) const {
  PoseParams p = gate_;
  p.outside_is_occupied = outside_ == 0.0f;
  return VoxelReader(*vol_, p).value(g);
}

ResolvedPose resolvePose(const PoseValueGrid& grid, const GripperSamples& samples, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const PoseParams& p) {
  return resolveWith(grid.volume(), grid, samples, p1, p2, p);
}

ResolvedPose resolvePose(const PoseValueGrid& grid, const GripperSamples& samples, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const PoseParams& p, PoseHints& hints) {
  return resolveWith(grid.volume(), grid, samples, p1, p2, p, &hints);
}

ResolvedPose resolvePose(const fusion::TsdfVolume& vol, const GripperSamples& samples, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const PoseParams& p, PoseHints& hints) {
  return resolveWith(vol, VoxelReader(vol, p), samples, p1, p2, p, &hints);
}

void evaluatePose(const PoseValueGrid& grid, const GripperSamples& samples, const Eigen::Isometry3d& T_W_tcp,
                  const PoseParams& p, double* min_value, double* sum_value) {
  (void)p;
  poseValues(grid.volume(), grid, samples, T_W_tcp, false, min_value, sum_value);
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
    const Eigen::Vector3d v = g.A * q + g.b;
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
