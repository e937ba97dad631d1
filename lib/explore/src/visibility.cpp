// Thesis Alg 4, eq 65-66 (the march) and the per-target preparation with Alg 3.
#include "probgrasp/explore/visibility.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/explore/ray_box.hpp"

namespace probgrasp::explore {

GridGeometry GridGeometry::of(const fusion::TsdfVolume& vol) {
  return {vol.origin(), vol.voxelSize(), vol.voxelDims(), vol.truncation()};
}

Eigen::AlignedBox3d GridGeometry::box() const {
  return {origin, origin + dims.cast<double>() * voxel_size_m};
}

bool GridGeometry::operator==(const GridGeometry& o) const {
  return origin == o.origin && voxel_size_m == o.voxel_size_m && dims == o.dims && truncation_m == o.truncation_m;
}

int64_t BoxRegion::voxelCount() const {
  const Eigen::Vector3i s = size();
  if ((s.array() <= 0).any()) return 0;
  return static_cast<int64_t>(s.x()) * s.y() * s.z();
}

bool BoxRegion::contains(const Eigen::Vector3i& ijk) const {
  return (ijk.array() >= lo.array()).all() && (ijk.array() < hi.array()).all();
}

int64_t BoxRegion::local(const Eigen::Vector3i& ijk) const {
  const Eigen::Vector3i l = ijk - lo, s = size();
  return l.x() + static_cast<int64_t>(s.x()) * (l.y() + static_cast<int64_t>(s.y()) * l.z());
}

Eigen::Vector3i BoxRegion::global(int64_t local) const {
  const Eigen::Vector3i s = size();
  const int64_t x = local % s.x(), yz = local / s.x();
  return lo + Eigen::Vector3i(static_cast<int>(x), static_cast<int>(yz % s.y()), static_cast<int>(yz / s.y()));
}

BoxRegion boxRegion(const GridGeometry& grid, const Eigen::AlignedBox3d& bbox) {
  // Voxel i has its centre at origin + (i + 1/2) h: inside [b0, b1] for
  // ceil((b0 - o)/h - 1/2) <= i <= floor((b1 - o)/h - 1/2).
  BoxRegion r;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::ceil((bbox.min()[a] - grid.origin[a]) / grid.voxel_size_m - 0.5);
    const double hi = std::floor((bbox.max()[a] - grid.origin[a]) / grid.voxel_size_m - 0.5) + 1.0;
    r.lo[a] = static_cast<int>(std::clamp(lo, 0.0, double(grid.dims[a])));
    r.hi[a] = static_cast<int>(std::clamp(hi, 0.0, double(grid.dims[a])));
    if (r.hi[a] < r.lo[a]) r.hi[a] = r.lo[a];
  }
  return r;
}

Eigen::AlignedBox3d regionCells(const GridGeometry& grid, const BoxRegion& box) {
  return {grid.origin + box.lo.cast<double>() * grid.voxel_size_m, grid.origin + box.hi.cast<double>() * grid.voxel_size_m};
}

std::optional<PreparedRay> prepareRay(const GridGeometry& grid, const BoxRegion& box, const Eigen::Vector3d& origin_W,
                                      const Eigen::Vector3d& direction_W, double step_voxels) {
  if (box.voxelCount() == 0) return std::nullopt;
  const RayInterval in_volume = intersectRayBox(origin_W, direction_W, grid.box());
  const RayInterval in_target = intersectRayBox(origin_W, direction_W, regionCells(grid, box));
  if (!in_volume.hit() || !in_target.hit() || in_target.d_max < 0) return std::nullopt;
  const double d0 = std::max(in_volume.d_min, 0.0);  // eq 65: d > 0, from the focal point on
  const double d1 = std::min(in_volume.d_max, in_target.d_max);
  if (!(d1 >= d0)) return std::nullopt;
  const double step_m = step_voxels * grid.voxel_size_m;
  PreparedRay r;
  r.start = ((origin_W + d0 * direction_W - grid.origin) / grid.voxel_size_m).cast<float>();
  r.step = (direction_W * step_voxels).cast<float>();
  r.steps = static_cast<int>(std::floor((d1 - d0) / step_m)) + 1;
  return r;
}

int8_t voxelClass(float mu, float W) {
  if (std::isnan(mu)) return 2;  // known-free: t = +1
  if (!(W > 0)) return 0;        // never observed
  if (mu < 0) return -1;
  if (mu == 0) return 0;
  return mu < 1 ? 1 : 2;
}

static_assert(fusion::kBlockSide == 8, "castRay splits voxel indices into blocks by shifts of 3");

void castRay(const fusion::TsdfVolume& vol, const BoxRegion& box, const PreparedRay& ray, uint8_t* mask,
             const float* value, double& sum, int64_t& count) {
  const Eigen::Vector3i dims = vol.voxelDims();
  const Eigen::Vector3i bdims = vol.blockDims();
  const Eigen::Vector3i bs = box.size();
  int8_t prev = 0;  // Alg 4: t_prev starts at 0, so the first sample never ends the ray
  for (int s = 0; s < ray.steps; ++s) {
    const Eigen::Vector3f g = ray.start + static_cast<float>(s) * ray.step;  // eq 65 in grid units
    const int x = static_cast<int>(std::floor(g.x())), y = static_cast<int>(std::floor(g.y())),
              z = static_cast<int>(std::floor(g.z()));
    if (x < 0 || y < 0 || z < 0 || x >= dims.x() || y >= dims.y() || z >= dims.z()) continue;  // rounding at a face
    const int32_t id = vol.blockIdLinear((x >> 3) + static_cast<int64_t>(bdims.x()) * ((y >> 3) + static_cast<int64_t>(bdims.y()) * (z >> 3)));
    int8_t cls = 0;  // unallocated block: never observed
    if (id >= 0) {
      const int off = fusion::voxelOffset(x & 7, y & 7, z & 7);
      cls = voxelClass(vol.channel(id, 0)[off], vol.channel(id, 1)[off]);
    }
    if (cls * prev < 0) break;  // the first sign change: a surface (from outside or inside)
    prev = cls;
    if (cls >= 2) continue;     // free or t >= 1: ignored
    const int lx = x - box.lo.x(), ly = y - box.lo.y(), lz = z - box.lo.z();
    if (lx < 0 || ly < 0 || lz < 0 || lx >= bs.x() || ly >= bs.y() || lz >= bs.z()) continue;
    const int64_t l = lx + static_cast<int64_t>(bs.x()) * (ly + static_cast<int64_t>(bs.y()) * lz);
    if (mask[l]) continue;
    mask[l] = 1;  // eq 66: each voxel once per candidate
    if (value) sum += value[l];
    ++count;
  }
}

}  // namespace probgrasp::explore
