// The projective TSDF integrators (eq 23-25, notes 1-3, 6): proposed (Alg 2), sensor-model
// (eq 33-34), bylow-exp/lin/const (eq 55) and traditional (eq 27-28, t clamped to 1).
//
// Per frame: (1) depth range filter and, for the sensor-model variants, per-pixel sigma_t^2
// from sigma_z(z, theta) with theta from the local normal; (2) blocks touched by the
// truncation band of a valid pixel (p +- xi, axis-aligned) are allocated (serially, in a
// fixed order); (3) every voxel of every touched block is projected (eq 23, nearest pixel
// centre) and updated in parallel. Each voxel is written by exactly one task and frames are
// applied in order, so the result is bit-identical for any thread count.
#include "tsdf_integrator.hpp"
#include "band_blocks_kernel.hpp"
#include "update_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::fusion::detail {
namespace {

std::vector<float> initialChannels(const FusionParams& p) {
  if (p.variant == Variant::Proposed) return {0.f, 0.f, static_cast<float>(p.tau0_sq), static_cast<float>(p.v0)};
  return {0.f, 0.f};
}

bool chooseDense(const FusionParams& p) {
  if (p.allocation == "dense") return true;
  if (p.allocation == "sparse") return false;
  const Eigen::Vector3d n = (p.bounds->sizes() / p.voxel_size_m).array().ceil();
  return n.prod() <= p.dense_auto_max_voxels;
}

struct Camera {
  float fx, fy, cx, cy;
  int w, h;
  Eigen::Matrix3f R_C_W;
  Eigen::Vector3f t_C_W;
};

/// Every voxel of every block in `ids` updated by the variant's block kernel (lane kernels
/// chosen once per frame for the CPU: update_kernel.hpp). Each block is written by one task.
void integrateBlocks(TsdfVolume& vol, Variant variant, const std::vector<int32_t>& ids, const Camera& cam,
                     const PreparedFrame& f, const UpdateConstants& k, float xi) {
  const BlockKernel kernel = updateKernels(variant, simdLevel()).block;
  const float vs = static_cast<float>(vol.voxelSize());
  const Eigen::Vector3d origin = vol.origin();
  FrameJob job{};
  for (int a = 0; a < 3; ++a) {
    job.dx[a] = cam.R_C_W(a, 0) * vs;
    job.dy[a] = cam.R_C_W(a, 1) * vs;
    job.dz[a] = cam.R_C_W(a, 2) * vs;
  }
  job.fx = cam.fx, job.fy = cam.fy, job.cx = cam.cx, job.cy = cam.cy;
  job.width = cam.w, job.height = cam.h;
  job.depth = f.depth.data();
  job.sigma_sq = f.sigma_sq.empty() ? nullptr : f.sigma_sq.data();
  job.xi = xi;
  job.k = k;
  const int nch = vol.channels();
  parallelForChunks(ids.size(), 8, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b) {
      const int32_t id = ids[b];
      BlockJob block{};
      for (int c = 0; c < nch; ++c) block.ch[c] = vol.channel(id, c);
      const Eigen::Vector3i bc = vol.blockCoord(id);
      const Eigen::Vector3d c0_W =
          origin + ((bc * kBlockSide).cast<double>() + Eigen::Vector3d::Constant(0.5)) * vol.voxelSize();
      const Eigen::Vector3f c0 = cam.R_C_W * c0_W.cast<float>() + cam.t_C_W;
      for (int a = 0; a < 3; ++a) block.c0[a] = c0[a];
      kernel(job, block);
    }
  });
}

}  // namespace

TsdfIntegrator::TsdfIntegrator(const FusionParams& params, const sensor::NoiseModel& noise)
    : params_(params), noise_(&noise) {
  if (!params_.bounds) throwUsageError("FusionParams::bounds", "the TSDF integrator needs resolved bounds");
  if (params_.variant == Variant::Open3D || params_.variant == Variant::Open3DScalable)
    throwUsageError("FusionParams::variant", "not a TSDF variant of this integrator");
  if (!(params_.max_depth_m > params_.min_depth_m))
    throwUsageError("FusionParams::max_depth_m", "must exceed FusionParams::min_depth_m");
  if (usesSigmaThreshold(params_.variant)) params_.sigma_threshold = resolveSigmaThreshold(params_, noise);
  volume_ = std::make_unique<TsdfVolume>(*params_.bounds, params_.voxel_size_m, params_.truncation_m,
                                         initialChannels(params_), params_.memory_limit_bytes, chooseDense(params_));
  params_.bounds = volume_->box();
  params_.allocation = volume_->dense() ? "dense" : "sparse";
  volume_->metadata = {{"variant", variantName(params_.variant)},
                       {"parameters", params_.toJson()},
                       {"noise_model", noise.name()},
                       {"noise_parameters", noise.parameters()}};
  stamp_.assign(static_cast<size_t>(volume_->blockDims().prod()), 0u);
}

std::vector<int32_t> TsdfIntegrator::touchedBlocks(const PreparedFrame& f, const Intrinsics& k,
                                                   const Transform& T_W_C) {
  TsdfVolume& vol = *volume_;
  if (vol.dense()) {
    // Every block whose box is (partly) in front of the camera and projects into the image.
    std::vector<int32_t> ids;
    const Transform T_C_W = T_W_C.inverse();
    const double blen = vol.voxelSize() * kBlockSide;
    for (int32_t id : vol.sortedBlockIds()) {
      const Eigen::Vector3d lo = vol.origin() + vol.blockCoord(id).cast<double>() * blen;
      bool any_front = false;
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      bool behind = false;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner = lo + Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1) * blen;
        const Eigen::Vector3d pc = T_C_W * corner;
        if (pc.z() <= 1e-9) {
          behind = true;
          continue;
        }
        any_front = true;
        const double u = k.fx * pc.x() / pc.z() + k.cx, v = k.fy * pc.y() / pc.z() + k.cy;
        umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
      }
      if (!any_front) continue;
      if (!behind && (umax < -0.5 || vmax < -0.5 || umin > k.width - 0.5 || vmin > k.height - 0.5)) continue;
      ids.push_back(id);
    }
    return ids;
  }
  // Sparse: blocks within +-xi (axis-aligned) of every valid back-projected pixel.
  ++frame_stamp_;
  const Eigen::Matrix3d R = T_W_C.linear();
  const Eigen::Vector3d t = T_W_C.translation();
  const double blen = vol.voxelSize() * kBlockSide;
  const Eigen::Vector3d org = vol.origin();
  const Eigen::Vector3i bd = vol.blockDims();
  const double xi = params_.truncation_m;
  const bool need_sigma = !f.sigma_sq.empty();
  const size_t grain = 8;
  const size_t chunks = (static_cast<size_t>(f.height) + grain - 1) / grain;
  std::vector<std::vector<int64_t>>& found = found_;  // reused: no fresh pages per frame
  found.resize(std::max(found.size(), chunks));
  for (auto& list : found) list.clear();
  // The grid coordinate of pixel (u, v) at depth z is g = z (A u + B_v) + C (block units):
  // R ((u - cx) z / fx, (v - cy) z / fy, z) + t - origin, divided by the block length, with
  // the divisions and the rotation hoisted out of the pixel loop (the per-pixel form cost
  // ~6 ms of a 640x480 frame). It differs from that form by rounding only, which moves a
  // block boundary test only where a band edge lies within ~1e-15 blocks of it.
  const Eigen::Vector3d A = R.col(0) / (k.fx * blen);
  const Eigen::Vector3d C = (t - org) / blen;
  const double xr = xi / blen;
  const BandKernels band = bandKernels(simdLevel());
  parallelForChunks(static_cast<size_t>(f.height), grain, [&](size_t v0, size_t v1) {
    std::vector<int64_t>& out = found[v0 / grain];
    constexpr size_t kRecent = 1024;  // direct-mapped by linear block index
    int64_t recent[kRecent];
    std::fill(std::begin(recent), std::end(recent), int64_t(-1));
    BandRow row;
    for (int a = 0; a < 3; ++a) row.A[a] = A[a], row.C[a] = C[a], row.hi_max[a] = bd[a] - 1;
    row.xr = xr;
    std::vector<int32_t> box_mem(static_cast<size_t>(f.width) * 7);
    BandBoxOut box;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = box_mem.data() + static_cast<size_t>(a) * f.width;
      box.hi[a] = box_mem.data() + static_cast<size_t>(a + 3) * f.width;
    }
    int32_t* list = box_mem.data() + static_cast<size_t>(6) * f.width;
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v) {
      const Eigen::Vector3d B = (R.col(1) * ((v - k.cy) / k.fy) + R.col(2)) / blen - A * k.cx;
      for (int a = 0; a < 3; ++a) row.B[a] = B[a];
      const float* depth = f.depth.data() + static_cast<size_t>(v) * f.width;
      const float* sig = need_sigma ? f.sigma_sq.data() + static_cast<size_t>(v) * f.width : nullptr;
      // the boxes of the whole row, then the pixels whose box is not the one just listed
      // (band_blocks_kernel.hpp)
      band.boxes(row, depth, f.width, box);
      const int n = band.changes(box, depth, sig, f.width, list);
      for (int i = 0; i < n; ++i) {
        const size_t q = static_cast<size_t>(list[i]);
        for (int bz = box.lo[2][q]; bz <= box.hi[2][q]; ++bz)
          for (int by = box.lo[1][q]; by <= box.hi[1][q]; ++by)
            for (int bx = box.lo[0][q]; bx <= box.hi[0][q]; ++bx) {
              // A block listed recently by this chunk is dropped: a later repeat in the same
              // list is never a first occurrence, so the ids below come out the same.
              const int64_t l = vol.linearBlock({bx, by, bz});
              int64_t& slot = recent[static_cast<size_t>(l) & (kRecent - 1)];
              if (slot == l) continue;
              slot = l;
              out.push_back(l);
            }
      }
    }
  });
  std::vector<int32_t> ids;
  for (const auto& list : found)
    for (int64_t l : list) {
      uint32_t& s = stamp_[static_cast<size_t>(l)];
      if (s == frame_stamp_) continue;
      s = frame_stamp_;
      ids.push_back(vol.allocate(l));
    }
  return ids;
}

void TsdfIntegrator::integrate(const DepthFrame& frame, const Intrinsics& k) {
  if (static_cast<double>(k.width) * k.height >= 2147483648.0)
    throwDataError(frame.source.empty() ? "frame " + std::to_string(frame.index) : frame.source, "depth",
                   "images of 2^31 pixels or more are not supported");
  const bool need_sigma = usesSigmaThreshold(params_.variant);
  PreparedFrame& f = prepared_;
  prepareFrame(frame, k, framePrepParams(params_, need_sigma ? noise_ : nullptr), f);
  counts_ += f.counts;
  const std::vector<int32_t> ids = touchedBlocks(f, k, frame.T_W_C);
  const Transform T_C_W = frame.T_W_C.inverse();
  Camera cam{static_cast<float>(k.fx),
             static_cast<float>(k.fy),
             static_cast<float>(k.cx),
             static_cast<float>(k.cy),
             k.width,
             k.height,
             T_C_W.linear().cast<float>(),
             T_C_W.translation().cast<float>()};
  const float xi = static_cast<float>(params_.truncation_m);
  const UpdateConstants uk{1.f / xi, static_cast<float>(params_.tau0_sq), static_cast<float>(params_.v0)};
  integrateBlocks(*volume_, params_.variant, ids, cam, f, uk, xi);
  ++frames_;
}

std::vector<SurfacePoint> TsdfIntegrator::extractSurface(const ExtractionParams& p) const {
  return fusion::extractSurface(*volume_, params_.variant, params_, p);
}

}  // namespace probgrasp::fusion::detail
