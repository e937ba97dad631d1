#pragma once
// The joint-space collision map of thesis 4.5.1 (THESIS-NOTES note 19): a grid over
// joints 1-6 at 7.5 deg between the joint limits (joint 7 is fixed, the thesis drops it);
// a cell is invalid when it is within `limit_margin_rad` of a joint limit, in
// self-collision (capsules) or of manipulability below `min_manipulability` at the chosen
// frame; only invalid cells with a valid L1 neighbour (the surface) are kept and
// organised in a 6-D KD-tree (nanoflann) for the k-nearest-neighbour queries of eq 85-87.
//
// Exact symmetries used by the build: manipulability and every capsule pair that does
// not involve link 0 are invariant to joint 1 (the whole arm rotates with it), so those
// are evaluated once per (q2..q6); only the link-0 pairs are re-checked per joint-1
// value, and skipped when the distal capsule cannot reach link 0's swept ball.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {

constexpr int kMapDims = 6;

struct CollisionMapParams {
  double step_rad = 7.5 * 3.14159265358979323846 / 180.0;
  double limit_margin_rad = 0.05;     ///< closer than this to a limit = invalid
  double min_manipulability = 0.02;   ///< eq 84 threshold m_thr
  std::string frame = "flange";       ///< frame whose manipulability is thresholded
  double fixed_last_joint_rad = NAN;  ///< joint 7 value during the build (NaN: ready pose)
  double table_height_m = NAN;        ///< optional table plane z [m] (NaN: none)
  /// Optional restricted region [rad] per grid joint (empty: the joint limits).
  std::vector<double> region_lower_rad, region_upper_rad;
  int leaf_size = 100;  ///< KD-tree leaf size (note 19); <= 0: no index built
  int index_parts = 0;  ///< KD-subtrees built in parallel (0: one per 25e6 cells, max 16)
};

struct CollisionMapStats {
  std::array<int, kMapDims> counts{};
  double cells = 0;
  double invalid_cells = 0;
  double surface_cells = 0;
  double build_seconds = 0;  ///< total = grid_seconds + index_seconds
  double grid_seconds = 0;   ///< validity grid + pruning
  double index_seconds = 0;  ///< KD-tree build
  double grid_bytes = 0;
  int index_parts = 0;        ///< KD-subtrees of the index
  double peak_rss_bytes = 0;  ///< process peak resident memory after the build (getrusage)
  std::array<double, kMapDims> lower_rad{}, last_value_rad{};  ///< first / last grid value per joint
  nlohmann::json toJson() const;
};

/// Grid geometry: value i of joint j is lower[j] + i * step.
struct GridSpec {
  std::array<double, kMapDims> lower{};
  std::array<int, kMapDims> counts{};
  double step = 0;
};
GridSpec makeGridSpec(const RobotModel& m, const CollisionMapParams& p);

/// The full configuration the map evaluates for grid point q6 (its first 6 joints): the
/// ready pose with joint 7 at p.fixed_last_joint_rad (the ready value when NaN).
Eigen::VectorXd mapConfiguration(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q6);

/// Brute-force validity of one grid point (the definition the build must reproduce): the
/// reasons below at mapConfiguration(q6), joint limits on the 6 grid joints only. A real
/// (7-joint) solution is checked with solutionInvalid (validity.hpp) instead.
bool configurationInvalid(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q6);

/// Why a configuration is invalid, every reason that holds (0: valid; configurationInvalid
/// is reasons != 0). For the surface-cell breakdown of `robot collision-map explain`.
/// kSelfCollision: a collision pair; kTableContact: a capsule below the table plane.
enum InvalidReason : unsigned { kNearJointLimit = 1, kLowManipulability = 2, kSelfCollision = 4, kTableContact = 8 };
constexpr unsigned kAllInvalidReasons = 15;
unsigned invalidityReasons(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q6);

class CollisionMap {
 public:
  CollisionMap();
  ~CollisionMap();
  CollisionMap(CollisionMap&&) noexcept;
  CollisionMap& operator=(CollisionMap&&) noexcept;

  const GridSpec& grid() const { return grid_; }
  size_t size() const { return count_; }
  /// Surface cell i as grid indices.
  const std::int8_t* cell(size_t i) const { return points_ + i * kMapDims; }
  Eigen::VectorXd configuration(size_t i) const;  ///< 6 joint values [rad]

  /// (Re)builds the KD-tree with the given leaf size. The index is `parts` nanoflann trees
  /// over contiguous slices of the stored cells (grid order after a build, so roughly
  /// joint-6 slabs; spatially coherent leaf runs after an earlier index), built in
  /// parallel (nanoflann 1.4 has no concurrent build); knn merges them exactly: the subtrees
  /// are searched nearest bounding box first with one shared k-best list, and a subtree
  /// whose box is farther than the current k-th distance is skipped.
  /// parts <= 0: one per 25e6 cells (at most 16). Afterwards the cells are stored in the
  /// trees' leaf order (cell numbering changes; a loaded map becomes an owned copy).
  void buildIndex(int leaf_size, int parts = 0);
  int indexParts() const;
  int leafSize() const;
  /// k nearest surface cells to q (first 6 joints used) — indices and L2 distances [rad],
  /// ascending distance (ties by cell index). Exact. Thread-safe (one scratch heap per thread).
  void knn(const Eigen::VectorXd& q, size_t k, std::vector<std::uint32_t>& idx, std::vector<float>& dist_rad) const;
  double indexBytes() const;

  const nlohmann::json& metadata() const { return meta_; }

  friend CollisionMap buildCollisionMap(const RobotModel&, const CollisionMapParams&, CollisionMapStats*);
  friend CollisionMap collisionMapFromCells(const GridSpec&, std::vector<std::int8_t>, nlohmann::json);
  friend void saveCollisionMap(const CollisionMap&, const std::string&);
  friend CollisionMap loadCollisionMap(const std::string&, int);

  struct Index;  ///< opaque KD-subtrees (collision_map.cpp)

 private:
  /// Stores the cells in the KD-subtrees' leaf order (an owned copy when they are not
  /// already), so each leaf's points are contiguous; renumbers the cells.
  void orderCellsAsIndex();
  GridSpec grid_;
  std::vector<std::int8_t> owned_;  ///< points when built in memory
  void* mapping_ = nullptr;         ///< mmap of a loaded file
  size_t mapping_bytes_ = 0;
  const std::int8_t* points_ = nullptr;
  size_t count_ = 0;
  nlohmann::json meta_;
  std::unique_ptr<Index> index_;
};

/// The map parameters a map file was built with (its header), for re-evaluating its cells.
CollisionMapParams collisionMapParamsOf(const CollisionMap& map);

/// Builds the map (parallel over fixed chunks; identical for any thread count).
CollisionMap buildCollisionMap(const RobotModel& m, const CollisionMapParams& p, CollisionMapStats* stats = nullptr);

/// The pruning step alone on a dense validity grid (for tests): invalid cells with a valid
/// L1 neighbour, in grid order (joint 1 fastest).
std::vector<std::int8_t> surfaceCells(const GridSpec& g, const std::vector<std::uint8_t>& invalid);

CollisionMap collisionMapFromCells(const GridSpec& g, std::vector<std::int8_t> cells, nlohmann::json meta);

/// Compact file: a JSON header line then int8 grid indices (6 per cell); written atomically,
/// with the KD-tree (when built) in `path`.kdtree.
void saveCollisionMap(const CollisionMap& map, const std::string& path);
/// Memory-maps the file; loads `path`.kdtree when its leaf size matches, else builds the
/// KD-tree (leaf_size <= 0: the file's leaf size).
CollisionMap loadCollisionMap(const std::string& path, int leaf_size = 0);

}  // namespace probgrasp::robot
