#pragma once
// Redundancy resolution in the TSDF (thesis 5.3, eq 108-109, THESIS-NOTES note 17).
//
// For a contact pair (p1, p2) the TCP sits at their midpoint with y along p1 - p2; the
// approach z rotates about y through the half circle whose palm side points up:
// z(k) = cos(phi_k) h + sin(phi_k) (-u), phi_k = k * step for k = 0..round(pi/step), where
// u is `up` made orthogonal to y and h = y x u (so k = 0 and the last k are horizontal, the
// middle one straight down). An axis parallel to `up` has no upper half circle: no pose.
// For each pose, the gripper's volume points (GripperModel::volumePoints at the pre-grasp
// opening, spacing = voxel size) are mapped into the volume and read at the nearest voxel
// (eq 18): measured -> mu (normalized), known-free -> +1, unknown or outside the volume ->
// occupied (value 0, so the pose fails). Eq 108: a pose is collision-free when the minimum
// is > 0; eq 109: among those, the largest sum wins. Beyond the truncation every voxel
// reads 1, so poses in open space tie exactly: among equal sums the approach closest to
// straight down (phi = pi/2) wins, then the smaller k.
//
// The eq 109 sum is exact: each value v (a float) counts as round(v * 2^40) / 2^40, which
// is v itself for every v >= 2^-17, and these are added as integers. So the sum does not
// depend on the order the points are read in, and ties are real ties.
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/grasp/gripper.hpp"

namespace probgrasp::grasp {

struct PoseParams {
  double angle_step_rad = 0.17453292519943295;  ///< pi/18
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  /// Pre-grasp opening (read by the planner): the gripper's maximum opening (default), or
  /// the grasp width plus 2 * opening_margin_m when `open_to_max` is false (capped at the
  /// maximum opening).
  bool open_to_max = true;
  double opening_margin_m = 0.01;
  bool outside_is_occupied = true;  ///< points outside the volume's box count as unknown
  /// Measured voxels with 0 < W < min_weight ("low-weight", below the extraction's
  /// reliability threshold) are read by `low_weight` (LowWeightRule). Never observed voxels
  /// (W = 0) stay occupied. 0 = the literal eq 108; a negative value means "the fusion's
  /// weight threshold" and is resolved by planGrasps (0 when used directly).
  /// Why a gate: with the D435 model, grazing-incidence pixels (sigma of centimetres) land in
  /// the truncation band in free space and turn known-free voxels into measured ones with
  /// W ~ 1e-3 and any sign; on a noisy sensor-rate recording thousands of them surround the
  /// object and block every approach (bench/grasp/RESULTS.md, "Low-weight voxels").
  double min_weight = -1;
  /// How a low-weight voxel reads (issue 14 defect 3):
  ///   Free        +1 (the old gate: a real surface seen once or twice does not block);
  ///   MeanSign    +1 where mu > 0, else mu (free only where its mean says free; for the
  ///               eq 108 decision the same as the literal rule, only the eq 109 sum differs);
  ///   Probability +1 where P(occupied) = Phi(-mu sqrt(W)) (sigma^2 = 1/W in the normalized
  ///               TSDF units of the proposed variant) is below `max_occupied_probability`,
  ///               else mu: thin evidence of a surface (|mu| small and W tiny, the grazing
  ///               phantoms) reads free, a surface seen a few times blocks.
  enum class LowWeightRule { Free, MeanSign, Probability };
  LowWeightRule low_weight = LowWeightRule::Probability;
  double max_occupied_probability = 0.55;
};

/// The eq 108 minimum and the eq 109 sum of one pose (normalized TSDF units).
struct PoseValue {
  double min_value = 0;
  double sum_value = 0;                          ///< 0 when the pose collides (eq 109 ranks free poses only)
  bool free() const { return min_value > 0.0; }  ///< eq 108
};

struct ResolvedPose {
  bool found = false;  ///< some pose of the half circle is collision-free
  Eigen::Isometry3d T_W_tcp = Eigen::Isometry3d::Identity();
  double min_value = 0;    ///< eq 108 minimum over the volume points (normalized)
  double sum_value = 0;    ///< eq 109 sum
  double clearance_m = 0;  ///< min_value * truncation
  /// Poses begun, and poses evaluated in full and free. Poses that could not win were cut
  /// short and are not counted as free.
  int poses_tested = 0, poses_free = 0;
  /// A sample point whose voxel is the same under every pose of the half circle (on or
  /// near the closing axis) reads <= 0, so no pose was scanned.
  bool rejected_on_axis = false;
  double approach_angle_rad = 0;  ///< phi of the winner
};

/// Precomputed gripper points for one volume (spacing = its voxel size) and opening.
struct GripperSamples {
  std::vector<Eigen::Vector3d> points_tcp;
  double opening_m = 0;
  /// Indices of the points within half a spacing of the closing axis (x = z = 0), for the
  /// exact whole-half-circle rejection (sampleGripper fills it; empty disables it).
  std::vector<std::uint32_t> near_axis;
  /// The order in which the search reads the points (a permutation; empty: their own
  /// order): the fingers, then the palm from its front face backwards.
  std::vector<std::uint32_t> probe_order;
  /// The points grouped into small bricks (a few spacings wide, fingers and palm apart) with
  /// each brick's bounding box in the TCP frame, in probe order (fingers, then the palm from
  /// its front face backwards); brick_points lists the point indices brick after brick.
  struct Brick {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
    std::uint32_t begin = 0, end = 0;  ///< range in brick_points
  };
  std::vector<Brick> bricks;
  std::vector<std::uint32_t> brick_points;
  /// The bricks in groups of up to 2 x 2 x 2 neighbours (consecutive in `bricks`, groups in
  /// the bricks' probe order) with each group's bounding box: a group whose box reads all 1
  /// is skipped without testing its bricks. Covers every brick (or is empty: no groups).
  struct BrickGroup {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
    std::uint32_t begin = 0, end = 0;  ///< range in bricks
  };
  std::vector<BrickGroup> groups;
};
GripperSamples sampleGripper(const GripperModel& g, double opening_m, double spacing_m);

/// The candidate TCP frames of the half circle, k = 0..round(pi/step) in order (TCP at the
/// midpoint, y = unit(p1 - p2), z(k) as above, x = y cross z); empty when the axis is
/// parallel to `up` or p1 == p2.
std::vector<Eigen::Isometry3d> approachPoses(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const PoseParams& p);

/// The eq 18 values of the voxels in `region` (world [m], widened to whole voxels and
/// clipped to the grid) copied once into one flat array, so that the many look-ups of a
/// planning call cost one index computation and one load instead of a block-table walk.
/// Points outside the region are read from the volume itself: results are identical to
/// reading the volume.
class PoseValueGrid {
 public:
  PoseValueGrid(const fusion::TsdfVolume& vol, const Eigen::AlignedBox3d& region, const PoseParams& p);
  const fusion::TsdfVolume& volume() const { return *vol_; }
  const PoseParams& params() const { return params_; }  ///< the eq 18 rule it was read with
  size_t voxels() const { return values_.size(); }

  /// True when every voxel of [lo, hi] (volume voxel coordinates, inclusive) lies in the
  /// copied region and reads exactly 1 (a summed table over tiles of kTile^3 voxels that
  /// hold a value other than 1; conservative at the tiles' granularity).
  bool allOne(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const {
    const Eigen::Vector3i l = lo - lo_, h = hi - lo_;
    if ((l.array() < 0).any() || (h.array() >= dims_.array()).any() || tiles_.x() == 0) return false;
    return noneMarked(not_one_, l, h);
  }
  /// True when no voxel of [lo, hi] (inclusive) is a blocking voxel of the approach sweep:
  /// observed (W > 0) and reading <= 0; never observed space (outside the volume, an
  /// unallocated block, W = 0) does not block it (minValueOf with unknown_free). The part
  /// of [lo, hi] outside the volume is never observed; false when the rest leaves the
  /// copied region (conservative at the tiles' granularity, like allOne).
  bool noneBlocking(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const {
    const Eigen::Vector3i l = lo.cwiseMax(0) - lo_, h = hi.cwiseMin(volume_dims_ - Eigen::Vector3i::Ones()) - lo_;
    if ((l.array() > h.array()).any()) return true;  // wholly outside the volume
    if ((l.array() < 0).any() || (h.array() >= dims_.array()).any() || tiles_.x() == 0) return false;
    return noneMarked(blocking_, l, h);
  }
  static constexpr int kTile = 2;

  /// Eq 18 value at grid coordinates g (voxel units from the volume's origin). Inline: it
  /// is the pose resolution's innermost operation.
  float value(const Eigen::Vector3d& g) const {
    const int i = static_cast<int>(std::floor(g.x())) - lo_.x(), j = static_cast<int>(std::floor(g.y())) - lo_.y(),
              k = static_cast<int>(std::floor(g.z())) - lo_.z();
    if (static_cast<unsigned>(i) < static_cast<unsigned>(dims_.x()) &&
        static_cast<unsigned>(j) < static_cast<unsigned>(dims_.y()) &&
        static_cast<unsigned>(k) < static_cast<unsigned>(dims_.z()))
      return values_[static_cast<size_t>(i) +
                     static_cast<size_t>(dims_.x()) * (static_cast<size_t>(j) + static_cast<size_t>(dims_.y()) * k)];
    return valueOutside(g);
  }

 private:
  float valueOutside(const Eigen::Vector3d& g) const;  ///< outside the copied region: the volume itself
  /// (tiles + 1)^3 prefix sums of a per-tile mark.
  using TileSums = std::vector<std::int32_t>;
  /// No tile meeting grid-local voxels [l, h] (inside the region) is marked.
  bool noneMarked(const TileSums& sat, const Eigen::Vector3i& l, const Eigen::Vector3i& h) const {
    const int x0 = l.x() / kTile, y0 = l.y() / kTile, z0 = l.z() / kTile;
    const int x1 = h.x() / kTile + 1, y1 = h.y() / kTile + 1, z1 = h.z() / kTile + 1;
    auto at = [&](int x, int y, int z) {
      return sat[static_cast<size_t>(x) + static_cast<size_t>(tiles_.x() + 1) *
                                              (static_cast<size_t>(y) + static_cast<size_t>(tiles_.y() + 1) * z)];
    };
    const std::int64_t n = std::int64_t(at(x1, y1, z1)) - at(x0, y1, z1) - at(x1, y0, z1) - at(x1, y1, z0) +
                           at(x0, y0, z1) + at(x0, y1, z0) + at(x1, y0, z0) - at(x0, y0, z0);
    return n == 0;
  }
  TileSums summed(const std::vector<std::uint8_t>& marks) const;
  const fusion::TsdfVolume* vol_;
  PoseParams params_;
  Eigen::Vector3i lo_, dims_, volume_dims_;
  std::vector<float> values_;
  Eigen::Vector3i tiles_ = Eigen::Vector3i::Zero();
  TileSums not_one_;   ///< tiles holding a value != 1 (allOne)
  TileSums blocking_;  ///< tiles holding an observed voxel that reads <= 0 (noneBlocking)
};

/// Eq 108-109 for one gripper sample set over one volume (read directly, or through a
/// PoseValueGrid, which gives the same answers faster). It keeps the sample points that
/// rejected recent poses and reads them first for the next pair (nearby pairs tend to
/// collide at the same gripper point): that only changes how soon a pose is rejected,
/// never the answer. The volume or grid and the samples must outlive the resolver.
class PoseResolver {
 public:
  PoseResolver(const fusion::TsdfVolume& vol, const GripperSamples& samples, const PoseParams& p);
  /// The grid's own eq 18 rule reads the voxels; `p` must carry the same rule (UsageError
  /// naming the field otherwise).
  PoseResolver(const PoseValueGrid& grid, const GripperSamples& samples, const PoseParams& p);

  /// The winning pose of eq 109 for the pair, or found = false.
  ResolvedPose resolve(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);
  /// Eq 108 minimum and eq 109 sum of one pose over all the samples.
  PoseValue evaluate(const Eigen::Isometry3d& T_W_tcp) const;

 private:
  const fusion::TsdfVolume* vol_;
  const PoseValueGrid* grid_;  ///< null: read the volume
  const GripperSamples* samples_;
  PoseParams params_;
  std::vector<std::uint32_t> hints_;  ///< points that rejected recent poses, most recent first
};

/// Eq 108 over arbitrary points (the execution checks' swept volumes): the smallest eq 18
/// value of points_tcp under T_W_tcp, skipping the points whose world position lies inside
/// `ignore` when given (the object moving with the hand); stops at the first value <= 0.
/// +inf when no point was read. `unknown_free`: points outside the volume's grid and
/// never-observed voxels (unallocated, or W = 0) are skipped, so only what was measured (or
/// carved free) decides (the approach sweep: the space the arm comes through is seen
/// little; the final pose keeps eq 108's unknown-is-occupied).
double minValueOf(const PoseValueGrid& grid, const std::vector<Eigen::Vector3d>& points_tcp,
                  const Eigen::Isometry3d& T_W_tcp, bool unknown_free, const Eigen::AlignedBox3d* ignore = nullptr);
double minValueOf(const fusion::TsdfVolume& vol, const PoseParams& p, const std::vector<Eigen::Vector3d>& points_tcp,
                  const Eigen::Isometry3d& T_W_tcp, bool unknown_free, const Eigen::AlignedBox3d* ignore = nullptr);

}  // namespace probgrasp::grasp
