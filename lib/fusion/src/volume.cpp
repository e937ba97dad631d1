#include "probgrasp/fusion/volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "perf_huge_pages.hpp"

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion {

VoxelState VoxelValue::state() const {
  if (std::isnan(mu)) return VoxelState::Free;
  return W > 0 ? VoxelState::Measured : VoxelState::Unknown;
}

TsdfVolume::TsdfVolume(const Eigen::AlignedBox3d& box, double voxel_size_m, double truncation_m,
                       std::vector<float> initial, double memory_limit_bytes, bool dense)
    : voxel_size_(voxel_size_m),
      truncation_(truncation_m),
      initial_(std::move(initial)),
      memory_limit_(memory_limit_bytes),
      dense_(dense) {
  if (!(voxel_size_m > 0) || !std::isfinite(voxel_size_m))
    throwUsageError("TsdfVolume::voxel_size_m", "must be > 0 metres");
  if (!(truncation_m > 0) || !std::isfinite(truncation_m))
    throwUsageError("TsdfVolume::truncation_m", "must be > 0 metres");
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite() || (box.sizes().array() <= 0).any())
    throwUsageError("TsdfVolume::box", "the volume box is empty");
  if (initial_.size() < 2) throwUsageError("fusion", "a volume needs at least the mu and W channels");
  origin_ = box.min();
  const double block_len = voxel_size_ * kBlockSide;
  for (int a = 0; a < 3; ++a) {
    const double n = std::ceil(box.sizes()[a] / block_len - 1e-9);
    if (n > 1e6) throwDataError("fusion", "memory_limit_gb", "the volume box has more than 1e6 blocks per side");
    block_dims_[a] = std::max(1, static_cast<int>(n));
  }
  const double table_entries = double(block_dims_.x()) * block_dims_.y() * block_dims_.z();
  const double table_bytes = table_entries * sizeof(int32_t);
  const double need = dense_ ? table_bytes + table_entries * bytesPerBlock() : table_bytes;
  if (need > memory_limit_)
    throwDataError("fusion", "memory_limit_gb",
                   fmt::format("the volume ({}x{}x{} voxels of {} mm, {}) needs {:.3f} GB, more than the limit of "
                               "{:.3f} GB",
                               block_dims_.x() * kBlockSide, block_dims_.y() * kBlockSide, block_dims_.z() * kBlockSide,
                               voxel_size_ * 1e3, dense_ ? "dense" : "block table", need / 1e9, memory_limit_ / 1e9));
  table_.assign(static_cast<size_t>(table_entries), -1);
  if (dense_) {
    block_coords_.reserve(table_.size());
    blocks_.reserve(table_.size());
    for (int64_t l = 0; l < static_cast<int64_t>(table_.size()); ++l) allocate(l);
  }
}

Eigen::AlignedBox3d TsdfVolume::box() const {
  return {origin_, origin_ + (block_dims_ * kBlockSide).cast<double>() * voxel_size_};
}

void TsdfVolume::checkMemory(size_t blocks) const {
  const double need = double(table_.size()) * sizeof(int32_t) + double(blocks) * bytesPerBlock();
  if (need > memory_limit_)
    throwDataError(
        "fusion", "memory_limit_gb",
        fmt::format("allocating {} blocks of {} voxels would need {:.3f} GB, more than the limit of {:.3f} GB", blocks,
                    kBlockVoxels, need / 1e9, memory_limit_ / 1e9));
}

int32_t TsdfVolume::allocate(int64_t linear) {
  int32_t& slot = table_[static_cast<size_t>(linear)];
  if (slot >= 0) return slot;
  if (!dense_) checkMemory(blocks_.size() + 1);
  const int nch = channels();
  if (chunk_free_blocks_ == 0) {
    // Geometric growth from 64 blocks to 2 MB chunks (then 2 MB each); 2 MB chunks are
    // 2 MB aligned and advised as huge pages: one page fault per chunk instead of 512.
    const size_t per = bytesPerBlock();
    const size_t max_blocks = std::max<size_t>(1, detail::kHugePageBytes / per);
    const size_t n = dense_ ? std::max<size_t>(1, table_.size() - blocks_.size())
                            : std::min(max_blocks, std::max<size_t>(64, blocks_.size()));
    size_t bytes = n * per;
    // Only whole 2 MB chunks go to huge pages; smaller (early) chunks are exact mallocs.
    void* mem = bytes >= detail::kHugePageBytes ? detail::allocateHugeAware(bytes, &bytes) : std::malloc(bytes);
    if (!mem) throwDataError("fusion", "memory_limit_gb", fmt::format("cannot allocate {} bytes of blocks", bytes));
    chunks_.emplace_back(static_cast<float*>(mem));
    chunk_bytes_total_ += bytes;
    chunk_next_ = static_cast<float*>(mem);
    chunk_free_blocks_ = bytes / per;
  }
  float* data = chunk_next_;
  chunk_next_ += static_cast<size_t>(kBlockVoxels) * nch;
  --chunk_free_blocks_;
  for (int c = 0; c < nch; ++c) std::fill_n(data + c * kBlockVoxels, kBlockVoxels, initial_[c]);
  blocks_.push_back(data);
  const int64_t bx = linear % block_dims_.x();
  const int64_t rest = linear / block_dims_.x();
  block_coords_.emplace_back(static_cast<int>(bx), static_cast<int>(rest % block_dims_.y()),
                             static_cast<int>(rest / block_dims_.y()));
  slot = static_cast<int32_t>(blocks_.size() - 1);
  return slot;
}

std::vector<int32_t> TsdfVolume::sortedBlockIds() const {
  std::vector<int32_t> ids(blockCount());
  std::iota(ids.begin(), ids.end(), 0);
  std::sort(ids.begin(), ids.end(),
            [&](int32_t a, int32_t b) { return linearBlock(blockCoord(a)) < linearBlock(blockCoord(b)); });
  return ids;
}

Eigen::Vector3i TsdfVolume::voxelIndex(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d g = (p_W - origin_) / voxel_size_;
  return {static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())),
          static_cast<int>(std::floor(g.z()))};
}

std::optional<VoxelValue> TsdfVolume::voxel(const Eigen::Vector3i& ijk) const {
  const Eigen::Vector3i dims = voxelDims();
  if ((ijk.array() < 0).any() || (ijk.array() >= dims.array()).any()) return std::nullopt;
  const Eigen::Vector3i bc = ijk / kBlockSide;
  const int32_t id = blockId(bc);
  if (id < 0) return std::nullopt;
  const Eigen::Vector3i l = ijk - bc * kBlockSide;
  const int off = voxelOffset(l.x(), l.y(), l.z());
  VoxelValue out;
  out.mu = channel(id, 0)[off];
  out.W = channel(id, 1)[off];
  if (channels() > 2) out.tau_sq = channel(id, 2)[off];
  if (channels() > 3) out.v = channel(id, 3)[off];
  return out;
}

void TsdfVolume::setVoxel(const Eigen::Vector3i& ijk, const VoxelValue& value) {
  const Eigen::Vector3i dims = voxelDims();
  if ((ijk.array() < 0).any() || (ijk.array() >= dims.array()).any())
    throwUsageError("voxel", "index outside the volume grid");
  const Eigen::Vector3i bc = ijk / kBlockSide;
  const int32_t id = allocate(linearBlock(bc));
  const Eigen::Vector3i l = ijk - bc * kBlockSide;
  const int off = voxelOffset(l.x(), l.y(), l.z());
  channel(id, 0)[off] = value.mu;
  channel(id, 1)[off] = value.W;
  if (channels() > 2) channel(id, 2)[off] = value.tau_sq;
  if (channels() > 3) channel(id, 3)[off] = value.v;
}

VoxelState TsdfVolume::state(const Eigen::Vector3d& p_W) const {
  const auto v = voxel(voxelIndex(p_W));
  return v ? v->state() : VoxelState::Unknown;
}

std::optional<double> TsdfVolume::distance(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d g = (p_W - origin_) / voxel_size_ - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d f0 = g.array().floor();
  const Eigen::Vector3i i0 = f0.cast<int>();
  const Eigen::Vector3d f = g - f0;
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3i o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const auto v = voxel(i0 + o);
    if (!v || v->state() != VoxelState::Measured) return std::nullopt;
    const double w = (o.x() ? f.x() : 1 - f.x()) * (o.y() ? f.y() : 1 - f.y()) * (o.z() ? f.z() : 1 - f.z());
    acc += w * v->mu;
  }
  return acc * truncation_;
}

// The blocks in use plus the table, as when every block was its own allocation; the chunk
// storage reserves at most one partly used chunk (<= 2 MB) more (chunk_bytes_total_).
size_t TsdfVolume::memoryBytes() const { return table_.size() * sizeof(int32_t) + blocks_.size() * bytesPerBlock(); }

void TsdfVolume::ChunkFree::operator()(float* p) const { std::free(p); }

}  // namespace probgrasp::fusion
