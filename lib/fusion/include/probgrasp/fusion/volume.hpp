#pragma once
// Block-sparse TSDF storage (pure data, no integration logic): the world box is cut into
// blocks of 8^3 voxels; a block is allocated when a frame's truncation band touches it
// (as Open3D's VoxelBlockGrid and voxblox do) or all at once (dense mode). Per voxel the
// channels a variant needs are stored structure-of-arrays inside each block:
//   channel 0: mu   normalized signed distance (t units, note 2); NaN = known-free (note 1)
//   channel 1: W    accumulated weight (estimation variance 1/W for proposed/sensor-model)
//   channel 2: tau^2 (proposed only, normalized units, signed)
//   channel 3: v     (proposed only)
// A voxel is unknown when W == 0 and mu is finite, known-free when mu is NaN, measured
// when W > 0.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace probgrasp::fusion {

inline constexpr int kBlockSide = 8;
inline constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;

enum class VoxelState { Unknown, Free, Measured };

struct VoxelValue {
  float mu = 0;  ///< normalized signed distance (NaN when free)
  float W = 0;
  float tau_sq = 0;  ///< 0 when the volume has no such channel
  float v = 0;
  VoxelState state() const;
};

class TsdfVolume {
 public:
  /// `box` is extended at its max corner to whole blocks. Throws UsageError for a
  /// non-positive voxel size / truncation or an empty box, DataError when the block table
  /// (or, dense, the whole volume) would exceed `memory_limit_bytes`.
  /// `initial` holds the value each channel gets on allocation (size = channels).
  TsdfVolume(const Eigen::AlignedBox3d& box, double voxel_size_m, double truncation_m, std::vector<float> initial,
             double memory_limit_bytes, bool dense);

  int channels() const { return static_cast<int>(initial_.size()); }
  const std::vector<float>& initialValues() const { return initial_; }
  double voxelSize() const { return voxel_size_; }
  double truncation() const { return truncation_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Vector3i& blockDims() const { return block_dims_; }
  Eigen::Vector3i voxelDims() const { return block_dims_ * kBlockSide; }
  Eigen::AlignedBox3d box() const;
  bool dense() const { return dense_; }
  double memoryLimitBytes() const { return memory_limit_; }

  /// Allocated blocks (ids 0..blockCount()-1 in allocation order).
  size_t blockCount() const { return block_coords_.size(); }
  size_t allocatedVoxels() const { return blockCount() * kBlockVoxels; }
  /// Block table entry: block id or -1 (coordinates must be inside blockDims()).
  int32_t blockId(const Eigen::Vector3i& bc) const { return table_[linearBlock(bc)]; }
  int32_t blockIdLinear(int64_t linear) const { return table_[static_cast<size_t>(linear)]; }
  int64_t linearBlock(const Eigen::Vector3i& bc) const {
    return bc.x() + static_cast<int64_t>(block_dims_.x()) * (bc.y() + static_cast<int64_t>(block_dims_.y()) * bc.z());
  }
  const Eigen::Vector3i& blockCoord(int32_t id) const { return block_coords_[static_cast<size_t>(id)]; }
  /// Allocates (serially) the block at table index `linear` if absent; returns its id.
  /// Throws DataError when the memory limit would be exceeded.
  int32_t allocate(int64_t linear);
  /// Block ids sorted by block coordinate (z, y, x): the canonical order of files and
  /// extraction, independent of the allocation history.
  std::vector<int32_t> sortedBlockIds() const;

  float* channel(int32_t id, int c) { return blocks_[static_cast<size_t>(id)] + c * kBlockVoxels; }
  const float* channel(int32_t id, int c) const { return blocks_[static_cast<size_t>(id)] + c * kBlockVoxels; }

  /// Voxel (i, j, k) of the whole grid; nullopt when outside the grid or unallocated.
  std::optional<VoxelValue> voxel(const Eigen::Vector3i& ijk) const;
  /// Writes a voxel (allocating its block): tests and file loading.
  void setVoxel(const Eigen::Vector3i& ijk, const VoxelValue& value);
  Eigen::Vector3d voxelCenter(const Eigen::Vector3i& ijk) const {
    return origin_ + (ijk.cast<double>() + Eigen::Vector3d::Constant(0.5)) * voxel_size_;
  }
  /// Grid index of the voxel whose cell contains p (may be outside the grid).
  Eigen::Vector3i voxelIndex(const Eigen::Vector3d& p_W) const;
  VoxelState state(const Eigen::Vector3d& p_W) const;
  /// Trilinear signed distance [m] at p (mu * xi), when all 8 surrounding voxels are measured.
  std::optional<double> distance(const Eigen::Vector3d& p_W) const;

  /// Bytes held: blocks plus the block table (blocks are carved from chunks of up to 2 MB;
  /// the newest chunk's unused part, < 2 MB, is not counted).
  size_t memoryBytes() const;
  size_t bytesPerBlock() const { return static_cast<size_t>(kBlockVoxels) * channels() * sizeof(float); }

  /// Free-form description stored in volume files (variant, parameters).
  nlohmann::json metadata = nlohmann::json::object();

 private:
  void checkMemory(size_t blocks) const;
  Eigen::Vector3d origin_;
  double voxel_size_;
  double truncation_;
  Eigen::Vector3i block_dims_;
  std::vector<float> initial_;
  double memory_limit_;
  bool dense_;
  std::vector<int32_t> table_;
  std::vector<Eigen::Vector3i> block_coords_;
  // Block storage: chunks (2 MB ones on transparent huge pages) carved into blocks, so that
  // allocating thousands of blocks costs a few allocations and page faults, not thousands.
  struct ChunkFree {
    void operator()(float* p) const;
  };
  std::vector<std::unique_ptr<float, ChunkFree>> chunks_;
  size_t chunk_bytes_total_ = 0;
  size_t chunk_free_blocks_ = 0;  ///< blocks left in the newest chunk
  float* chunk_next_ = nullptr;
  std::vector<float*> blocks_;
};

/// Voxel offset inside a block.
inline int voxelOffset(int x, int y, int z) { return x + kBlockSide * (y + kBlockSide * z); }

}  // namespace probgrasp::fusion
