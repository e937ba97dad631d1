// Redundancy resolution in the TSDF (thesis 5.3, eq 108-109, THESIS-NOTES note 17);
// the conventions are those of pose_resolution.hpp.
#include "probgrasp/grasp/pose_resolution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "probgrasp/core/error.hpp"

namespace probgrasp::grasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Eq 18 look-up of one voxel: measured -> mu, known-free -> +1, unknown / unallocated /
// outside -> 0 (occupied: the pose fails, note 17), or +1 outside when the caller says so.
// Written against the block table directly: this is the planner's innermost loop.
class VoxelReader {
 public:
  VoxelReader(const fusion::TsdfVolume& vol, const PoseParams& p)
      : vol_(vol), dims_(vol.voxelDims()), outside_(p.outside_is_occupied ? 0.0f : 1.0f) {}

  float value(const Eigen::Vector3d& g) const {  // g = grid coordinates (voxel units)
    const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
              k = static_cast<int>(std::floor(g.z()));
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) return outside_;
    const int bx = i / fusion::kBlockSide, by = j / fusion::kBlockSide, bz = k / fusion::kBlockSide;
    const int32_t id = vol_.blockId(Eigen::Vector3i(bx, by, bz));
    if (id < 0) return 0.0f;
    const int off = fusion::voxelOffset(i - bx * fusion::kBlockSide, j - by * fusion::kBlockSide,
                                        k - bz * fusion::kBlockSide);
    const float mu = vol_.channel(id, 0)[off];
    if (std::isnan(mu)) return 1.0f;
    return vol_.channel(id, 1)[off] > 0.0f ? mu : 0.0f;
  }

 private:
  const fusion::TsdfVolume& vol_;
  Eigen::Vector3i dims_;
  float outside_;
};

// Min and sum over the samples; with `stop_at_collision` it returns as soon as a value is
// <= 0 (the pose is then rejected by eq 108 and its sum is not needed). With a finite
// `beat`, it also returns (*complete = false) once the sum can no longer exceed `beat`:
// every value is <= 1, so sum + remaining points is an upper bound.
template <typename Reader>
void poseValues(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& s,
                const Eigen::Isometry3d& T_W_tcp, bool stop_at_collision, double* min_value, double* sum_value,
                double beat = -std::numeric_limits<double>::infinity(), bool* complete = nullptr) {
  // Grid coordinates directly: g = A p + b with A = R / h, b = (t - origin) / h.
  const double inv_h = 1.0 / vol.voxelSize();
  const Eigen::Matrix3d A = T_W_tcp.linear() * inv_h;
  const Eigen::Vector3d b = (T_W_tcp.translation() - vol.origin()) * inv_h;
  double mn = std::numeric_limits<double>::infinity(), sum = 0.0;
  const size_t n = s.points_tcp.size();
  if (complete) *complete = true;
  for (size_t i = 0; i < n; ++i) {
    const double v = reader.value(A * s.points_tcp[i] + b);
    sum += v;
    if (v < mn) {
      mn = v;
      if (stop_at_collision && mn <= 0.0) break;
    }
    // Checked only below 1: a value of 1 leaves the bound unchanged.
    if (v < 1.0 && sum + static_cast<double>(n - i - 1) < beat) {
      if (complete) *complete = false;
      break;
    }
  }
  *min_value = n == 0 ? 0.0 : mn;
  *sum_value = sum;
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
  s.points_tcp = fingers.volumePoints(opening_m, spacing_m);
  const std::vector<Eigen::Vector3d> rest = palm.volumePoints(opening_m, spacing_m);
  s.points_tcp.insert(s.points_tcp.end(), rest.begin(), rest.end());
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

template <typename Reader>
ResolvedPose resolveWith(const fusion::TsdfVolume& vol, const Reader& reader, const GripperSamples& samples,
                         const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const PoseParams& p) {
  ResolvedPose out;
  const std::vector<Eigen::Isometry3d> poses = approachPoses(p1, p2, p);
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
  for (const int k : order) {
    if (!p.exhaustive && out.found && out.sum_value >= n) break;  // all ones: unbeatable
    double mn = 0, sum = 0;
    bool complete = true;
    const double beat = (!p.exhaustive && out.found) ? out.sum_value - margin : -std::numeric_limits<double>::infinity();
    poseValues(vol, reader, samples, poses[static_cast<size_t>(k)], true, &mn, &sum, beat, &complete);
    ++out.poses_tested;
    if (!complete || !(mn > 0.0)) continue;  // cannot win, or eq 108 collision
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

}  // namespace

ResolvedPose resolvePose(const fusion::TsdfVolume& vol, const GripperModel& g, const GripperSamples& samples,
                         const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const PoseParams& p) {
  (void)g;  // the samples already hold the gripper at its pre-grasp opening
  return resolveWith(vol, VoxelReader(vol, p), samples, p1, p2, p);
}

PoseValueGrid::PoseValueGrid(const fusion::TsdfVolume& vol, const Eigen::AlignedBox3d& region, const PoseParams& p)
    : vol_(&vol), grid_dims_(vol.voxelDims()), outside_(p.outside_is_occupied ? 0.0f : 1.0f) {
  const VoxelReader reader(vol, p);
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
  (void)reader;
  // Block by block (one table look-up per block), the same eq 18 rule as VoxelReader.
  constexpr int B = fusion::kBlockSide;
  const Eigen::Vector3i b0 = lo_ / B, b1 = (hi - Eigen::Vector3i::Ones()) / B;
  for (int bz = b0.z(); bz <= b1.z(); ++bz)
    for (int by = b0.y(); by <= b1.y(); ++by)
      for (int bx = b0.x(); bx <= b1.x(); ++bx) {
        const int32_t id = vol.blockId(Eigen::Vector3i(bx, by, bz));
        if (id < 0) continue;
        const float* mu = vol.channel(id, 0);
        const float* W = vol.channel(id, 1);
        for (int z = std::max(lo_.z(), bz * B); z < std::min(hi.z(), bz * B + B); ++z)
          for (int y = std::max(lo_.y(), by * B); y < std::min(hi.y(), by * B + B); ++y)
            for (int x = std::max(lo_.x(), bx * B); x < std::min(hi.x(), bx * B + B); ++x) {
              const int off = fusion::voxelOffset(x - bx * B, y - by * B, z - bz * B);
              const float m = mu[off];
              values_[static_cast<size_t>(x - lo_.x()) +
                      static_cast<size_t>(dims_.x()) * (static_cast<size_t>(y - lo_.y()) +
                                                        static_cast<size_t>(dims_.y()) * (z - lo_.z()))] =
                  std::isnan(m) ? 1.0f : (W[off] > 0.0f ? m : 0.0f);
            }
      }
}

float PoseValueGrid::value(const Eigen::Vector3d& g) const {
  const int i = static_cast<int>(std::floor(g.x())) - lo_.x(), j = static_cast<int>(std::floor(g.y())) - lo_.y(),
            k = static_cast<int>(std::floor(g.z())) - lo_.z();
  if (static_cast<unsigned>(i) < static_cast<unsigned>(dims_.x()) &&
      static_cast<unsigned>(j) < static_cast<unsigned>(dims_.y()) &&
      static_cast<unsigned>(k) < static_cast<unsigned>(dims_.z()))
    return values_[static_cast<size_t>(i) + static_cast<size_t>(dims_.x()) * (static_cast<size_t>(j) +
                                                                              static_cast<size_t>(dims_.y()) * k)];
  PoseParams p;
  p.outside_is_occupied = outside_ == 0.0f;
  return VoxelReader(*vol_, p).value(g);  // outside the copied region: the volume itself
}

ResolvedPose resolvePose(const PoseValueGrid& grid, const GripperSamples& samples, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const PoseParams& p) {
  return resolveWith(grid.volume(), grid, samples, p1, p2, p);
}

void evaluatePose(const PoseValueGrid& grid, const GripperSamples& samples, const Eigen::Isometry3d& T_W_tcp,
                  const PoseParams& p, double* min_value, double* sum_value) {
  (void)p;
  poseValues(grid.volume(), grid, samples, T_W_tcp, false, min_value, sum_value);
}

}  // namespace probgrasp::grasp
