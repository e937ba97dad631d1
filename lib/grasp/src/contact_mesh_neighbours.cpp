// Eq 96 neighbourhood: crossings that share a marching-cubes triangle. The triangles come
// from fusion::extractMesh (vtkFlyingEdges3D); every mesh vertex lies on one voxel edge,
// which names the crossing it stands for.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "contact_crossings.hpp"
#include "probgrasp/fusion/mesh.hpp"

namespace probgrasp::grasp::detail {
namespace {

/// Copies the measured voxels of [lo, hi] (mu and W only) into a small volume whose grid
/// is aligned with the source's, so that meshing costs what the target box costs.
fusion::TsdfVolume copyRegion(const fusion::TsdfVolume& vol, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi,
                              double memory_limit) {
  const double vs = vol.voxelSize();
  const Eigen::AlignedBox3d box(vol.origin() + lo.cast<double>() * vs,
                                vol.origin() + (hi + Eigen::Vector3i::Ones()).cast<double>() * vs);
  fusion::TsdfVolume sub(box, vs, vol.truncation(), {0.f, 0.f}, memory_limit, false);
  const Eigen::Vector3i blo = lo / fusion::kBlockSide, bhi = hi / fusion::kBlockSide;
  for (int bz = blo.z(); bz <= bhi.z(); ++bz)
    for (int by = blo.y(); by <= bhi.y(); ++by)
      for (int bx = blo.x(); bx <= bhi.x(); ++bx) {
        const int32_t id = vol.blockId({bx, by, bz});
        if (id < 0) continue;
        const float* mu = vol.channel(id, 0);
        const float* W = vol.channel(id, 1);
        const Eigen::Vector3i base(bx * fusion::kBlockSide, by * fusion::kBlockSide, bz * fusion::kBlockSide);
        for (int z = 0; z < fusion::kBlockSide; ++z)
          for (int y = 0; y < fusion::kBlockSide; ++y)
            for (int x = 0; x < fusion::kBlockSide; ++x) {
              const Eigen::Vector3i ijk = base + Eigen::Vector3i(x, y, z);
              if ((ijk.array() < lo.array()).any() || (ijk.array() > hi.array()).any()) continue;
              const int off = fusion::voxelOffset(x, y, z);
              if (!(W[off] > 0.f) || !std::isfinite(mu[off])) continue;
              const Eigen::Vector3i s = ijk - lo;
              const Eigen::Vector3i sbc(s.x() >> 3, s.y() >> 3, s.z() >> 3);
              int32_t sid = sub.blockId(sbc);
              if (sid < 0) sid = sub.allocate(sub.linearBlock(sbc));
              const int soff = fusion::voxelOffset(s.x() & 7, s.y() & 7, s.z() & 7);
              sub.channel(sid, 0)[soff] = mu[off];
              sub.channel(sid, 1)[soff] = W[off];
            }
      }
  return sub;
}

}  // namespace

NeighbourAngles meshNeighbourAngles(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, bool apply_threshold,
                                    const std::vector<Crossing>& crossings) {
  NeighbourAngles out;
  out.min_cos.assign(crossings.size(), std::numeric_limits<double>::infinity());
  out.has_neighbour.assign(crossings.size(), 0);
  const Eigen::Vector3i dims = vol.voxelDims();
  Eigen::Vector3i lo = dims, hi = Eigen::Vector3i::Constant(-1);
  std::unordered_map<int64_t, uint32_t> edge_to_crossing;
  auto key = [&](const Eigen::Vector3i& v, int axis) {
    return (v.x() + int64_t(dims.x()) * (v.y() + int64_t(dims.y()) * v.z())) * 3 + axis;
  };
  for (size_t i = 0; i < crossings.size(); ++i) {
    if (!crossings[i].usable) continue;
    const Contact& c = crossings[i].contact;
    lo = lo.cwiseMin(c.voxel);
    hi = hi.cwiseMax(c.voxel + Eigen::Vector3i::Unit(c.axis));
    edge_to_crossing.emplace(key(c.voxel, c.axis), static_cast<uint32_t>(i));
  }
  if (edge_to_crossing.empty()) return out;
  // One voxel of margin holds every cube that has a crossing edge; two for safety.
  lo = (lo - Eigen::Vector3i::Constant(2)).cwiseMax(0);
  hi = (hi + Eigen::Vector3i::Constant(2)).cwiseMin(dims - Eigen::Vector3i::Ones());
  const fusion::TsdfVolume sub = copyRegion(vol, lo, hi, fp.memory_limit_bytes);
  fusion::ExtractionParams ep;
  ep.apply_threshold = apply_threshold;
  const fusion::MeshResult mesh = fusion::extractMesh(sub, fp, ep);

  // Mesh vertex -> crossing: two grid coordinates are integers, the third names the edge.
  const double vs = vol.voxelSize();
  const Eigen::Vector3d c0 = sub.voxelCenter(Eigen::Vector3i::Zero());
  const double tol = 1e-3;  // voxels; float vertices are far more precise than this
  std::vector<int64_t> vertex_crossing(mesh.mesh.vertices.size(), -1);
  for (size_t v = 0; v < mesh.mesh.vertices.size(); ++v) {
    const Eigen::Vector3d q = mesh.mesh.vertices[v].cast<double>();
    const Eigen::Vector3d g = (q - c0) / vs + lo.cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      if (std::abs(g[b] - std::round(g[b])) > tol || std::abs(g[c] - std::round(g[c])) > tol) continue;
      Eigen::Vector3i v0;
      v0[b] = static_cast<int>(std::round(g[b]));
      v0[c] = static_cast<int>(std::round(g[c]));
      // A vertex at a voxel centre (within tol) may stand for the edge on either side.
      const int f0 = static_cast<int>(std::floor(g[a] - tol)), f1 = static_cast<int>(std::floor(g[a] + tol));
      for (int f = f0; f <= f1; ++f) {
        v0[a] = f;
        if ((v0.array() < 0).any() || (v0.array() >= dims.array()).any()) continue;
        const auto it = edge_to_crossing.find(key(v0, a));
        if (it == edge_to_crossing.end()) continue;
        const double d = (crossings[it->second].contact.position - q).norm();
        if (d < best) {
          best = d;
          vertex_crossing[v] = it->second;
        }
      }
    }
  }
  for (const Eigen::Vector3i& t : mesh.mesh.triangles)
    for (int k = 0; k < 3; ++k)
      out.link(vertex_crossing[static_cast<size_t>(t[k])], vertex_crossing[static_cast<size_t>(t[(k + 1) % 3])],
               crossings);
  return out;
}

}  // namespace probgrasp::grasp::detail
