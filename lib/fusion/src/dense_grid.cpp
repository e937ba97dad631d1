#include "probgrasp/fusion/dense_grid.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion {

std::vector<float> denseChannel(const TsdfVolume& vol, int c) {
  if (c < 0 || c >= vol.channels())
    throwUsageError("channel",
                    "the volume has " + std::to_string(vol.channels()) + " channels, not channel " + std::to_string(c));
  const Eigen::Vector3i n = vol.voxelDims();
  const double voxels = double(n.x()) * n.y() * n.z();
  if (voxels * sizeof(float) > vol.memoryLimitBytes())
    throwDataError("dense grid", "memory_limit_gb",
                   "a dense copy of " + std::to_string(voxels) + " voxels exceeds the limit");
  std::vector<float> out(static_cast<size_t>(voxels), vol.initialValues()[static_cast<size_t>(c)]);
  for (size_t id = 0; id < vol.blockCount(); ++id) {
    const float* src = vol.channel(static_cast<int32_t>(id), c);
    const Eigen::Vector3i base = vol.blockCoord(static_cast<int32_t>(id)) * kBlockSide;
    for (int z = 0; z < kBlockSide; ++z)
      for (int y = 0; y < kBlockSide; ++y)
        for (int x = 0; x < kBlockSide; ++x) {
          const size_t i = static_cast<size_t>(base.x() + x), j = static_cast<size_t>(base.y() + y),
                       k = static_cast<size_t>(base.z() + z);
          out[(i * static_cast<size_t>(n.y()) + j) * static_cast<size_t>(n.z()) + k] = src[voxelOffset(x, y, z)];
        }
  }
  return out;
}

std::vector<float> sigmaFromWeights(const std::vector<float>& W) {
  std::vector<float> s(W.size());
  for (size_t i = 0; i < W.size(); ++i)
    // float arithmetic as in extraction (sigma_p of extractSurface), so the two agree bit for bit
    s[i] = W[i] > 0 ? std::sqrt(1.f / W[i]) : std::numeric_limits<float>::infinity();
  return s;
}

}  // namespace probgrasp::fusion
