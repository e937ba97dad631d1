// Thesis Alg 4, eq 65-66 (the march) and the per-target preparation with Alg 3.
#include "probgrasp/explore/visibility.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/explore/ray_box.hpp"

namespace probgrasp::explore {

GridGeometry GridGeometry::of(const fusion::TsdfVolume& vol) {
  return {vol.origin(), vol.voxelSize(), vol.voxelDims(), vol.truncation()};
}

Eigen::AlignedBox3d GridGeometry::box() const { return {origin, origin + dims.cast<double>() * voxel_size_m}; }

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
  return {grid.origin + box.lo.cast<double>() * grid.voxel_size_m,
          grid.origin + box.hi.cast<double>() * grid.voxel_size_m};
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

VoxelClassGrid VoxelClassGrid::of(const fusion::TsdfVolume& vol, std::optional<BoxRegion> part) {
  VoxelClassGrid g;
  const BoxRegion p = part ? *part : BoxRegion{Eigen::Vector3i::Zero(), vol.voxelDims()};
  g.lo = p.lo;
  g.dims = p.size().cwiseMax(0);
  const int64_t nx = g.dims.x(), nxy = nx * g.dims.y();
  g.cls.assign(static_cast<size_t>(nxy * g.dims.z()), 0);  // unallocated blocks: never observed
  if (g.cls.empty()) return g;
  const Eigen::Vector3i b0 = p.lo / fusion::kBlockSide, b1 = (p.hi - Eigen::Vector3i::Ones()) / fusion::kBlockSide;
  parallelForChunks(static_cast<size_t>(b1.z() - b0.z() + 1), 1, [&](size_t c0, size_t c1) {
    for (int bz = b0.z() + static_cast<int>(c0); bz < b0.z() + static_cast<int>(c1); ++bz)
      for (int by = b0.y(); by <= b1.y(); ++by)
        for (int bx = b0.x(); bx <= b1.x(); ++bx) {
          const int32_t id = vol.blockId({bx, by, bz});
          if (id < 0) continue;
          const float* mu = vol.channel(id, 0);
          const float* W = vol.channel(id, 1);
          for (int z = 0; z < fusion::kBlockSide; ++z)
            for (int y = 0; y < fusion::kBlockSide; ++y)
              for (int x = 0; x < fusion::kBlockSide; ++x) {
                const Eigen::Vector3i q =
                    Eigen::Vector3i(bx, by, bz) * fusion::kBlockSide + Eigen::Vector3i(x, y, z) - g.lo;
                if ((q.array() < 0).any() || (q.array() >= g.dims.array()).any()) continue;
                const int o = fusion::voxelOffset(x, y, z);
                g.cls[static_cast<size_t>(q.x() + nx * q.y() + nxy * q.z())] = voxelClass(mu[o], W[o]);
              }
        }
  });
  return g;
}

BoxRegion rayHull(const GridGeometry& grid, const std::vector<PreparedRay>& rays, const BoxRegion& start) {
  Eigen::Vector3i lo = start.lo, hi = start.hi;
  for (const PreparedRay& r : rays)
    for (const Eigen::Vector3f& p : {r.start, Eigen::Vector3f(r.start + float(r.steps - 1) * r.step)}) {
      const Eigen::Vector3i v = p.array().floor().cast<int>();
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v + Eigen::Vector3i::Ones());
    }
  return {lo.cwiseMax(0), hi.cwiseMin(grid.dims)};
}

void castRay(const VoxelClassGrid& grid, const BoxRegion& box, const PreparedRay& ray, uint8_t* mask,
             const float* value, double& sum, int64_t& count) {
  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  const Eigen::Vector3f start = ray.start - grid.lo.cast<float>();
  const int64_t nxy = static_cast<int64_t>(nx) * ny;
  const int8_t* cls = grid.cls.data();
  const Eigen::Vector3i bs = box.size();
  const int64_t bsxy = static_cast<int64_t>(bs.x()) * bs.y();
  int8_t prev = 0;  // Alg 4: t_prev starts at 0, so the first sample never ends the ray
  for (int s = 0; s < ray.steps; ++s) {
    const float fs = static_cast<float>(s);
    // eq 65 in grid units. Samples lie inside the volume up to rounding, so truncation is
    // the floor except within rounding below 0 (the face voxel, harmless).
    const int x = static_cast<int>(start.x() + fs * ray.step.x()), y = static_cast<int>(start.y() + fs * ray.step.y()),
              z = static_cast<int>(start.z() + fs * ray.step.z());
    if (static_cast<unsigned>(x) >= static_cast<unsigned>(nx) ||
        static_cast<unsigned>(y) >= static_cast<unsigned>(ny) || static_cast<unsigned>(z) >= static_cast<unsigned>(nz))
      continue;  // rounding at a face (or, in a part, outside it)
    const int8_t c = cls[x + nx * y + nxy * z];
    if (c * prev < 0) break;  // the first sign change: a surface (from outside or inside)
    prev = c;
    if (c >= 2) continue;  // free or t >= 1: ignored
    const unsigned lx = static_cast<unsigned>(x + grid.lo.x() - box.lo.x()),
                   ly = static_cast<unsigned>(y + grid.lo.y() - box.lo.y()),
                   lz = static_cast<unsigned>(z + grid.lo.z() - box.lo.z());
    if (lx >= static_cast<unsigned>(bs.x()) || ly >= static_cast<unsigned>(bs.y()) ||
        lz >= static_cast<unsigned>(bs.z()))
      continue;
    const int64_t l = lx + static_cast<int64_t>(bs.x()) * ly + bsxy * lz;
    if (mask[l]) continue;
    mask[l] = 1;  // eq 66: each voxel once per candidate
    if (value) sum += value[l];
    ++count;
  }
}

}  // namespace probgrasp::explore
