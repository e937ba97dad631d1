// Eq 96 neighbourhood straight from the marching-cubes case table: two crossings are mesh
// neighbours when one triangle of a cube's triangulation has a vertex on each of their
// edges. fusion::extractMesh runs vtkFlyingEdges3D, whose triangles per cube are those of
// VTK's vtkMarchingCubesTriangleCases for the cube's case (corners with value >= 0 set),
// invalid voxels reading +1, and keeps a triangle only when all three of its edges join
// two valid voxels. Walking the cubes around the crossings with that same table gives the
// same neighbour pairs as meshing and matching vertices back to edges
// (contact_mesh_neighbours.cpp, kept as the reference), without building a mesh.
#include <algorithm>
#include <cmath>
#include <limits>

#include <vtkMarchingCubesTriangleCases.h>

#include "contact_crossings.hpp"

namespace probgrasp::grasp::detail {
namespace {

// vtkMarchingCubes' cube: vertex offsets and the corners of its 12 edges.
constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
constexpr int kEdge[12][2] = {{0, 1}, {1, 2}, {3, 2}, {0, 3}, {4, 5}, {5, 6},
                              {7, 6}, {4, 7}, {0, 4}, {1, 5}, {3, 7}, {2, 6}};

}  // namespace

NeighbourAngles meshNeighbourAnglesFromCases(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                                             bool apply_threshold, const std::vector<Crossing>& crossings) {
  NeighbourAngles out;
  out.min_cos.assign(crossings.size(), std::numeric_limits<double>::infinity());
  out.has_neighbour.assign(crossings.size(), 0);
  const Eigen::Vector3i dims = vol.voxelDims();
  Eigen::Vector3i lo = dims, hi = Eigen::Vector3i::Constant(-1);
  bool any = false;
  for (const Crossing& c : crossings) {
    if (!c.usable) continue;
    lo = lo.cwiseMin(c.contact.voxel);
    hi = hi.cwiseMax(c.contact.voxel + Eigen::Vector3i::Unit(c.contact.axis));
    any = true;
  }
  if (!any) return out;
  // Every cube with a crossing edge has its corners within one voxel of the edge's ends.
  lo = (lo - Eigen::Vector3i::Ones()).cwiseMax(0);
  hi = (hi + Eigen::Vector3i::Ones()).cwiseMin(dims - Eigen::Vector3i::Ones());
  const Eigen::Vector3i n = hi - lo + Eigen::Vector3i::Ones();
  const size_t count = size_t(n.x()) * size_t(n.y()) * size_t(n.z());
  auto lin = [&](int x, int y, int z) { return size_t(x) + size_t(n.x()) * (size_t(y) + size_t(n.y()) * size_t(z)); };

  // Dense copy of the region as extractMesh sees it: valid voxels carry mu, the rest +1.
  const ThresholdRule rule = ThresholdRule::of(fp, apply_threshold);
  std::vector<float> value(count, 1.0f);
  std::vector<unsigned char> valid(count, 0);
  constexpr int B = fusion::kBlockSide;
  for (int bz = lo.z() / B; bz <= hi.z() / B; ++bz)
    for (int by = lo.y() / B; by <= hi.y() / B; ++by)
      for (int bx = lo.x() / B; bx <= hi.x() / B; ++bx) {
        const int32_t id = vol.blockId({bx, by, bz});
        if (id < 0) continue;
        const float* mu = vol.channel(id, 0);
        const float* W = vol.channel(id, 1);
        for (int z = std::max(lo.z(), bz * B); z <= std::min(hi.z(), bz * B + B - 1); ++z)
          for (int y = std::max(lo.y(), by * B); y <= std::min(hi.y(), by * B + B - 1); ++y)
            for (int x = std::max(lo.x(), bx * B); x <= std::min(hi.x(), bx * B + B - 1); ++x) {
              const int off = fusion::voxelOffset(x - bx * B, y - by * B, z - bz * B);
              if (!(W[off] > 0.f) || !std::isfinite(mu[off]) || !rule.accept(W[off])) continue;
              const size_t i = lin(x - lo.x(), y - lo.y(), z - lo.z());
              value[i] = mu[off];
              valid[i] = 1;
            }
      }
  // Edge (lower voxel, axis) -> usable crossing.
  std::vector<int32_t> edge_crossing(count * 3, -1);
  for (size_t i = 0; i < crossings.size(); ++i) {
    if (!crossings[i].usable) continue;
    const Eigen::Vector3i v = crossings[i].contact.voxel - lo;
    edge_crossing[lin(v.x(), v.y(), v.z()) * 3 + size_t(crossings[i].contact.axis)] = static_cast<int32_t>(i);
  }
  // The cubes around each crossing edge (the four that share it), each visited once.
  std::vector<unsigned char> seen(count, 0);
  const vtkMarchingCubesTriangleCases* cases = vtkMarchingCubesTriangleCases::GetCases();
  for (const Crossing& cr : crossings) {
    if (!cr.usable) continue;
    const int a = cr.contact.axis, b = (a + 1) % 3, c = (a + 2) % 3;
    for (int db = -1; db <= 0; ++db)
      for (int dc = -1; dc <= 0; ++dc) {
        Eigen::Vector3i o = cr.contact.voxel - lo;
        o[b] += db;
        o[c] += dc;
        if ((o.array() < 0).any() || (o.array() + 1 >= n.array()).any()) continue;  // cube leaves the grid
        const size_t oi = lin(o.x(), o.y(), o.z());
        if (seen[oi]) continue;
        seen[oi] = 1;
        size_t corner[8];
        int index = 0;
        for (int k = 0; k < 8; ++k) {
          corner[k] = lin(o.x() + kCorner[k][0], o.y() + kCorner[k][1], o.z() + kCorner[k][2]);
          if (value[corner[k]] >= 0.0f) index |= 1 << k;
        }
        // The crossing (or -1) on each cube edge, -2 when the edge does not join two
        // valid voxels (extractMesh drops every triangle with a vertex there).
        int32_t on_edge[12];
        for (int e = 0; e < 12; ++e) {
          const int u = kEdge[e][0], w = kEdge[e][1];
          if (!valid[corner[u]] || !valid[corner[w]]) {
            on_edge[e] = -2;
            continue;
          }
          int axis = 0;
          while (kCorner[u][axis] == kCorner[w][axis]) ++axis;
          on_edge[e] = edge_crossing[corner[u] * 3 + size_t(axis)];  // u is the lower end
        }
        for (const int* t = cases[index].edges; t[0] > -1; t += 3) {
          const int32_t v[3] = {on_edge[t[0]], on_edge[t[1]], on_edge[t[2]]};
          if (v[0] == -2 || v[1] == -2 || v[2] == -2) continue;
          for (int k = 0; k < 3; ++k) out.link(v[k], v[(k + 1) % 3], crossings);
        }
      }
  }
  return out;
}

}  // namespace probgrasp::grasp::detail
