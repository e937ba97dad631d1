// PoseValueGrid (pose_resolution.hpp): a region's eq 18 values copied once, with a summed
// table of the tiles that read something other than 1 (for brick skipping).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "pose_eq18.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

namespace probgrasp::grasp {
namespace {

// The tiles (kTile voxels along x) of one row: `busy` where a value is not 1 (allOne),
// `blocking` where an observed voxel (W > 0) reads <= 0 (noneBlocking).
struct RowMarks {
  std::uint8_t* busy;
  std::uint8_t* blocking;
};

// Eq 18 values of voxels [x, x1) of one row (mu, W indexed like out) into out, L::W voxels
// at a time, with the row's tile marks. Returns where it stopped (fewer than L::W voxels
// left).
template <class L>
int eq18Lanes(const float* mu, const float* W, const detail::Gate& g, int x, int x1, float* out, RowMarks m) {
  constexpr int T = PoseValueGrid::kTile;
  const typename L::F one = L::set1(1.0f), zero = L::set1(0.0f);
  for (; x + L::W <= x1; x += L::W) {
    const typename L::F v = detail::eq18<L>(L::load(mu + x), W + x, g);
    L::store(out + x, v);
    const int is_one = L::maskBits(L::cmpeq(v, one));
    const int blocks = L::maskBits(L::and_(L::cmple(v, zero), L::cmpgt(L::load(W + x), zero)));
    for (int k = 0; k < L::W; ++k) {
      m.busy[(x + k) / T] |= static_cast<std::uint8_t>(((is_one >> k) & 1) ^ 1);
      m.blocking[(x + k) / T] |= static_cast<std::uint8_t>((blocks >> k) & 1);
    }
  }
  return x;
}

void eq18Row(const float* mu, const float* W, const detail::Gate& g, int x0, int x1, float* out, RowMarks m) {
  int x = x0;
#if defined(__SSE2__)
  x = eq18Lanes<simd::Sse2>(mu, W, g, x, x1, out, m);
#endif
  eq18Lanes<simd::Scalar>(mu, W, g, x, x1, out, m);
}

}  // namespace

PoseValueGrid::PoseValueGrid(const fusion::TsdfVolume& vol, const Eigen::AlignedBox3d& region, const PoseParams& p)
    : vol_(&vol), params_(p) {
  const detail::Gate gate(p);
  const Eigen::Vector3i grid_dims = vol.voxelDims();
  Eigen::Vector3i hi;
  for (int a = 0; a < 3; ++a) {
    lo_[a] = std::clamp(static_cast<int>(std::floor((region.min()[a] - vol.origin()[a]) / vol.voxelSize())), 0,
                        grid_dims[a]);
    hi[a] =
        std::clamp(static_cast<int>(std::ceil((region.max()[a] - vol.origin()[a]) / vol.voxelSize())), 0, grid_dims[a]);
  }
  dims_ = (hi - lo_).cwiseMax(0);
  volume_dims_ = grid_dims;
  values_.assign(static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z(), 0.0f);  // unallocated: unknown
  if (values_.empty()) return;
  // Tiles holding a value other than 1 (allOne's summed table); unallocated voxels read 0.
  tiles_ = (dims_ + Eigen::Vector3i::Constant(kTile - 1)) / kTile;
  const size_t tx = static_cast<size_t>(tiles_.x()), ty = static_cast<size_t>(tiles_.y());
  std::vector<std::uint8_t> busy(tx * ty * static_cast<size_t>(tiles_.z()), 0), blocking(busy.size(), 0);
  auto tileOf = [&](int x, int y, int z) {  // grid-local voxel -> tile
    return static_cast<size_t>(x / kTile) + tx * (static_cast<size_t>(y / kTile) + ty * static_cast<size_t>(z / kTile));
  };
  // Block by block (one table look-up per block), a row of voxels at a time.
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
            eq18Row(mu + off, W + off, gate, l.x(), h.x(), row,
                    {busy.data() + tileOf(0, y, z), blocking.data() + tileOf(0, y, z)});
          }
      }
  not_one_ = summed(busy);
  blocking_ = summed(blocking);
}

PoseValueGrid::TileSums PoseValueGrid::summed(const std::vector<std::uint8_t>& marks) const {
  const size_t tx = static_cast<size_t>(tiles_.x()), ty = static_cast<size_t>(tiles_.y());
  const size_t sx = tx + 1, sy = ty + 1;
  TileSums sat(sx * sy * static_cast<size_t>(tiles_.z() + 1), 0);
  for (size_t z = 1; z <= static_cast<size_t>(tiles_.z()); ++z)
    for (size_t y = 1; y <= ty; ++y)
      for (size_t x = 1; x <= tx; ++x)
        sat[x + sx * (y + sy * z)] = marks[(x - 1) + tx * ((y - 1) + ty * (z - 1))] + sat[(x - 1) + sx * (y + sy * z)] +
                                     sat[x + sx * ((y - 1) + sy * z)] + sat[x + sx * (y + sy * (z - 1))] -
                                     sat[(x - 1) + sx * ((y - 1) + sy * z)] - sat[(x - 1) + sx * (y + sy * (z - 1))] -
                                     sat[x + sx * ((y - 1) + sy * (z - 1))] +
                                     sat[(x - 1) + sx * ((y - 1) + sy * (z - 1))];
  return sat;
}

float PoseValueGrid::valueOutside(const Eigen::Vector3d& g) const {
  return detail::VoxelReader(*vol_, params_).value(g);
}

}  // namespace probgrasp::grasp
