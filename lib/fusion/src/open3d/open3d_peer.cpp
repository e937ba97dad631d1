// The real Open3D 0.16 library as two more variants behind the Integrator interface:
//   open3d          t::geometry::VoxelBlockGrid on CPU (tsdf + weight, 8^3 blocks)
//   open3d-scalable pipelines::integration::ScalableTSDFVolume (the legacy volume)
// Both are Newcombe-style running averages with t clamped to 1 (like `traditional`).
// Pitfalls handled (issue 3): the VoxelBlockGrid projects with a truncating cast, so 0.5 px
// is added to cx, cy to get nearest-pixel rounding (Open3D issue 7580); its extraction keeps
// `weight > threshold`, so W >= W_thr is asked for as W_thr - 0.5 (weights are integers);
// the legacy volume takes float depth in metres. Points come back sorted by position so the
// output does not depend on Open3D's thread scheduling; weights are looked up in the voxel
// pair the point lies between (sigma = 1/sqrt(W)).
#include "open3d_peer.hpp"
#include "frame_prep.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/core/Tensor.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <open3d/pipelines/integration/UniformTSDFVolume.h>
#include <open3d/t/geometry/Image.h>
#include <open3d/t/geometry/PointCloud.h>
#include <open3d/t/geometry/VoxelBlockGrid.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::fusion::detail {
namespace {
namespace o3c = open3d::core;
namespace o3t = open3d::t::geometry;
namespace o3i = open3d::pipelines::integration;

class Open3DIntegrator : public Integrator {
 public:
  explicit Open3DIntegrator(const FusionParams& p) : params_(p), scalable_(p.variant == Variant::Open3DScalable) {
    vs_ = params_.voxel_size_m;
    g0_ = (params_.bounds->min() / vs_).array().floor().cast<int>();
    // Our grid is aligned to Open3D's sample points: VoxelBlockGrid samples at g * vs,
    // the legacy volume at (g + 0.5) * vs.
    origin_ = g0_.cast<double>() * vs_ - Eigen::Vector3d::Constant(scalable_ ? 0.0 : 0.5 * vs_);
    const Eigen::AlignedBox3d box(origin_, params_.bounds->max());
    // A probe volume only to check the memory limit on the block table.
    TsdfVolume probe(box, vs_, params_.truncation_m, {0.f, 0.f}, params_.memory_limit_bytes, false);
    params_.bounds = probe.box();
    params_.allocation = "sparse";
    if (scalable_) {
      legacy_ = std::make_unique<o3i::ScalableTSDFVolume>(vs_, params_.truncation_m, o3i::TSDFVolumeColorType::NoColor,
                                                          params_.open3d_volume_unit_resolution, 4);
    } else {
      vbg_ = std::make_unique<o3t::VoxelBlockGrid>(std::vector<std::string>{"tsdf", "weight"},
                                                   std::vector<o3c::Dtype>{o3c::Float32, o3c::Float32},
                                                   std::vector<o3c::SizeVector>{{1}, {1}}, static_cast<float>(vs_),
                                                   kBlockSide, params_.open3d_block_count, o3c::Device("CPU:0"));
    }
  }

  void integrate(const DepthFrame& frame, const Intrinsics& k) override {
    if (frame.depth.width() != k.width || frame.depth.height() != k.height)
      throwDataError(frame.source.empty() ? "frame " + std::to_string(frame.index) : frame.source, "depth",
                     "image size does not match the intrinsics");
#ifdef _OPENMP
    omp_set_num_threads(threadCount());
#endif
    // The cuts of the count-weighted variants (depth range; with PixelMask::Common also no
    // normal / beyond the max incidence), counted per reason: one body for all variants.
    prepareFrame(frame, k, framePrepParams(params_, nullptr), prepared_);
    counts_ += prepared_.counts;
    std::vector<float> depth(prepared_.depth.begin(), prepared_.depth.end());
    const Eigen::Matrix4d E = frame.T_W_C.inverse().matrix();  // Open3D extrinsic: world -> camera
    if (scalable_) {
      open3d::geometry::Image d, c;
      d.Prepare(k.width, k.height, 1, 4);
      std::memcpy(d.data_.data(), depth.data(), depth.size() * sizeof(float));
      c.Prepare(k.width, k.height, 1, 4);
      std::memcpy(c.data_.data(), depth.data(), depth.size() * sizeof(float));
      const open3d::geometry::RGBDImage rgbd(c, d);
      const open3d::camera::PinholeCameraIntrinsic intr(k.width, k.height, k.fx, k.fy, k.cx, k.cy);
      legacy_->Integrate(rgbd, intr, E);
    } else {
      const o3c::Tensor dt(depth, {k.height, k.width, 1}, o3c::Float32);
      const o3t::Image img(dt);
      const o3c::Tensor K(std::vector<double>{k.fx, 0, k.cx + 0.5, 0, k.fy, k.cy + 0.5, 0, 0, 1}, {3, 3}, o3c::Float64);
      std::vector<double> e(16);
      for (int r = 0; r < 4; ++r)
        for (int cc = 0; cc < 4; ++cc) e[r * 4 + cc] = E(r, cc);
      const o3c::Tensor Et(e, {4, 4}, o3c::Float64);
      const float mult = static_cast<float>(params_.truncation_m / vs_);
      const float dmax = static_cast<float>(params_.max_depth_m);
      const o3c::Tensor blocks = vbg_->GetUniqueBlockCoordinates(img, K, Et, 1.0f, dmax, mult);
      vbg_->Integrate(blocks, img, K, Et, 1.0f, dmax, mult);
    }
    dirty_ = true;
  }

  std::vector<SurfacePoint> extractSurface(const ExtractionParams& p) const override {
    std::vector<Eigen::Vector3f> pos, nrm;
    if (scalable_) {
      const auto pcd = legacy_->ExtractPointCloud();
      for (size_t i = 0; i < pcd->points_.size(); ++i) {
        pos.push_back(pcd->points_[i].cast<float>());
        nrm.push_back(pcd->HasNormals() ? Eigen::Vector3f(pcd->normals_[i].cast<float>()) : Eigen::Vector3f::Zero());
      }
    } else {
      const float thr = p.apply_threshold ? static_cast<float>(params_.weight_threshold - 0.5) : 0.f;
      const o3t::PointCloud pcd = vbg_->ExtractPointCloud(thr);
      if (pcd.HasPointPositions()) {
        const o3c::Tensor P = pcd.GetPointPositions().To(o3c::Float32).Contiguous();
        const float* pp = P.GetDataPtr<float>();
        const int64_t n = P.GetLength();
        o3c::Tensor N;
        const float* np = nullptr;
        if (pcd.HasPointNormals()) {
          N = pcd.GetPointNormals().To(o3c::Float32).Contiguous();
          np = N.GetDataPtr<float>();
        }
        for (int64_t i = 0; i < n; ++i) {
          pos.emplace_back(pp[3 * i], pp[3 * i + 1], pp[3 * i + 2]);
          nrm.push_back(np ? Eigen::Vector3f(np[3 * i], np[3 * i + 1], np[3 * i + 2]) : Eigen::Vector3f::Zero());
        }
      }
    }
    const TsdfVolume& vol = volume();
    std::vector<SurfacePoint> out;
    out.reserve(pos.size());
    for (size_t i = 0; i < pos.size(); ++i) {
      if (p.crop && !p.crop->contains(pos[i].cast<double>())) continue;
      SurfacePoint sp;
      sp.position = pos[i];
      const float nn = nrm[i].norm();
      sp.normal = nn > 0 ? Eigen::Vector3f(nrm[i] / nn) : Eigen::Vector3f::Zero();
      pairWeights(vol, pos[i].cast<double>(), sp.w1, sp.w2);
      sp.weight = std::min(sp.w1, sp.w2);
      if (p.apply_threshold && scalable_ && !(sp.weight >= params_.weight_threshold)) continue;
      sp.sigma = sp.weight > 0 ? 1.f / std::sqrt(sp.weight) : INFINITY;
      out.push_back(sp);
    }
    std::sort(out.begin(), out.end(), [](const SurfacePoint& a, const SurfacePoint& b) {
      for (int d = 2; d >= 0; --d)
        if (a.position[d] != b.position[d]) return a.position[d] < b.position[d];
      return false;
    });
    return out;
  }

  size_t memoryBytes() const override {
    if (scalable_) {
      size_t n = 0;
      for (const auto& kv : legacy_->volume_units_) n += kv.second.volume_->voxels_.size();
      return n * sizeof(open3d::geometry::TSDFVoxel) + legacy_->volume_units_.size() * 64;
    }
    const int64_t cap = vbg_->GetHashMap().GetCapacity();
    return static_cast<size_t>(cap) * (kBlockVoxels * 8 + 3 * sizeof(int32_t) + 8);
  }
  size_t allocatedVoxels() const override {
    if (scalable_) {
      size_t n = 0;
      for (const auto& kv : legacy_->volume_units_) n += kv.second.volume_->voxels_.size();
      return n;
    }
    return static_cast<size_t>(vbg_->GetHashMap().Size()) * kBlockVoxels;
  }
  const FusionParams& params() const override { return params_; }
  const PixelCounts& pixelCounts() const override { return counts_; }

  const TsdfVolume& volume() const override {
    if (cache_ && !dirty_) return *cache_;
    auto vol =
        std::make_unique<TsdfVolume>(Eigen::AlignedBox3d(origin_, params_.bounds->max()), vs_, params_.truncation_m,
                                     std::vector<float>{0.f, 0.f}, params_.memory_limit_bytes, false);
    const Eigen::Vector3i dims = vol->voxelDims();
    auto put = [&](const Eigen::Vector3i& g, float tsdf, float w) {
      const Eigen::Vector3i ijk = g - g0_;
      if ((ijk.array() < 0).any() || (ijk.array() >= dims.array()).any() || !(w > 0)) return;
      VoxelValue v;
      v.mu = tsdf;
      v.W = w;
      vol->setVoxel(ijk, v);
    };
    if (scalable_) {
      for (const auto& kv : legacy_->volume_units_) {
        const auto& u = *kv.second.volume_;
        const Eigen::Vector3i base = kv.first * u.resolution_;
        for (int x = 0; x < u.resolution_; ++x)
          for (int y = 0; y < u.resolution_; ++y)
            for (int z = 0; z < u.resolution_; ++z) {
              const auto& vx = u.voxels_[static_cast<size_t>(u.IndexOf(x, y, z))];
              put(base + Eigen::Vector3i(x, y, z), vx.tsdf_, vx.weight_);
            }
      }
    } else {
      auto [coords, flat] = const_cast<o3t::VoxelBlockGrid&>(*vbg_).GetVoxelCoordinatesAndFlattenedIndices();
      const o3c::Tensor C = coords.To(o3c::Float32).Contiguous();
      const o3c::Tensor F = flat.To(o3c::Int64).Contiguous();
      const o3c::Tensor T = vbg_->GetAttribute("tsdf").Reshape({-1}).Contiguous();
      const o3c::Tensor W = vbg_->GetAttribute("weight").Reshape({-1}).Contiguous();
      const float* c = C.GetDataPtr<float>();
      const int64_t* f = F.GetDataPtr<int64_t>();
      const float* t = T.GetDataPtr<float>();
      const float* w = W.GetDataPtr<float>();
      for (int64_t i = 0; i < F.GetLength(); ++i) {
        const Eigen::Vector3i g(static_cast<int>(std::lround(c[3 * i] / vs_)),
                                static_cast<int>(std::lround(c[3 * i + 1] / vs_)),
                                static_cast<int>(std::lround(c[3 * i + 2] / vs_)));
        put(g, t[f[i]], w[f[i]]);
      }
    }
    vol->metadata = {{"variant", variantName(params_.variant)},
                     {"parameters", params_.toJson()},
                     {"converted_from", scalable_ ? "open3d ScalableTSDFVolume" : "open3d VoxelBlockGrid"}};
    cache_ = std::move(vol);
    dirty_ = false;
    return *cache_;
  }

 private:
  /// Weights of the N6 voxel pair whose edge the point lies on.
  static void pairWeights(const TsdfVolume& vol, const Eigen::Vector3d& p, float& w1, float& w2) {
    const Eigen::Vector3d g = (p - vol.origin()) / vol.voxelSize() - Eigen::Vector3d::Constant(0.5);
    int axis = 0;
    double best = -1;
    for (int a = 0; a < 3; ++a) {
      const double d = std::abs(g[a] - std::round(g[a]));
      if (d > best) best = d, axis = a;
    }
    Eigen::Vector3i i0(static_cast<int>(std::lround(g.x())), static_cast<int>(std::lround(g.y())),
                       static_cast<int>(std::lround(g.z())));
    i0[axis] = static_cast<int>(std::floor(g[axis]));
    Eigen::Vector3i i1 = i0;
    i1[axis] += 1;
    const auto a = vol.voxel(i0), b = vol.voxel(i1);
    w1 = a ? a->W : 0.f;
    w2 = b ? b->W : 0.f;
  }

  FusionParams params_;
  PreparedFrame prepared_;  ///< per-frame buffers, reused
  PixelCounts counts_;
  bool scalable_;
  double vs_;
  Eigen::Vector3i g0_;
  Eigen::Vector3d origin_;
  std::unique_ptr<o3t::VoxelBlockGrid> vbg_;
  std::unique_ptr<o3i::ScalableTSDFVolume> legacy_;
  mutable std::unique_ptr<TsdfVolume> cache_;
  mutable bool dirty_ = true;
};

}  // namespace

std::unique_ptr<Integrator> makeOpen3DIntegrator(const FusionParams& params) {
  return std::make_unique<Open3DIntegrator>(params);
}

}  // namespace probgrasp::fusion::detail
