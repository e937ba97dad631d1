// makeIntegrator, autoBounds and fuseSequence: the facade over the integrators.
#include "probgrasp/fusion/fusion.hpp"

#include <algorithm>
#include <array>

#include <cmath>

#include <spdlog/spdlog.h>

#include "frame_range.hpp"
#include "open3d/open3d_peer.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/progress.hpp"
#include "tsdf_integrator.hpp"

namespace probgrasp::fusion {

std::unique_ptr<Integrator> makeIntegrator(const FusionParams& params_in, const sensor::NoiseModel& noise) {
  const FusionParams params = withSensorLimits(params_in, noise);
  if (!variantAvailable(params.variant))
    throwUsageError("FusionParams::variant",
                    variantName(params.variant) + " is not available in this build (PROBGRASP_WITH_OPEN3D=OFF)");
  if (!params.bounds)
    throwUsageError("FusionParams::bounds", "makeIntegrator needs bounds (use autoBounds or fuseSequence)");
  if (params.variant == Variant::Open3D || params.variant == Variant::Open3DScalable) {
#ifdef PROBGRASP_FUSION_WITH_OPEN3D
    return detail::makeOpen3DIntegrator(params);
#endif
  }
  return std::make_unique<detail::TsdfIntegrator>(params, noise);
}

Eigen::AlignedBox3d autoBounds(const Sequence& seq, const FusionParams& params, size_t first, size_t last) {
  last = std::min(last, seq.size());
  const Intrinsics& k = seq.intrinsics();
  // Per-axis quantiles of the back-projected points instead of their extremes: a few
  // flying pixels at depth edges or at grazing incidence (sigma of decimetres in the
  // noise models near 85 deg) otherwise set the box (a 20 x 15 x 5 cm bin fused into
  // a 0.70 m tall volume). Samples are every stride-th pixel, so long recordings keep
  // at most kMaxSamples points in memory.
  constexpr double kQuantile = 0.005;     // of the samples, per side and axis
  constexpr double kGrowFraction = 0.05;  // of the robust extent, per side
  constexpr size_t kMaxSamples = 4'000'000;
  const size_t pixels = static_cast<size_t>(k.width) * static_cast<size_t>(k.height);
  const size_t total = pixels * (last > first ? last - first : 0);
  const size_t stride = std::max<size_t>(1, (total + kMaxSamples - 1) / kMaxSamples);
  std::array<std::vector<float>, 3> axis;
  size_t counter = 0;
  for (size_t i = first; i < last; ++i) {
    const DepthFrame f = seq.frame(i);
    const Eigen::Matrix3d R = f.T_W_C.linear();
    const Eigen::Vector3d t = f.T_W_C.translation();
    for (int v = 0; v < f.depth.height(); ++v)
      for (int u = 0; u < f.depth.width(); ++u) {
        if (counter++ % stride != 0) continue;
        const double z = f.depth(u, v);
        if (!(z >= params.min_depth_m && z <= params.max_depth_m)) continue;
        const Eigen::Vector3d p = R * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z) + t;
        for (int a = 0; a < 3; ++a) axis[a].push_back(static_cast<float>(p[a]));
      }
  }
  if (axis[0].empty())
    throwDataError(seq.metadata().spec, "depth", "no valid depth pixel in the selected frames: cannot choose bounds");
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) {
    std::vector<float>& x = axis[a];
    const size_t n = x.size();
    const size_t i_lo = static_cast<size_t>(kQuantile * static_cast<double>(n - 1));
    const size_t i_hi = n - 1 - i_lo;
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(i_lo), x.end());
    lo[a] = x[i_lo];
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(i_hi), x.end());
    hi[a] = x[i_hi];
  }
  const Eigen::Vector3d grow =
      (hi - lo) * kGrowFraction + Eigen::Vector3d::Constant(params.truncation_m + params.voxel_size_m);
  return {lo - grow, hi + grow};
}

FusionResult fuseSequence(const Sequence& seq, const FusionParams& params_in, const sensor::NoiseModel& noise,
                          StageTimer* timer, size_t first, size_t last) {
  if (seq.size() == 0) throwDataError(seq.metadata().spec, "frames", "the sequence has no frames (nothing to fuse)");
  last = clampFrameRange(seq, first, last);
  FusionParams params = withSensorLimits(params_in, noise);  // the bounds and the ICP use the sensor's range
  if (!params.bounds) {
    StageTimer::Scope s(timer, "bounds");
    params.bounds = autoBounds(seq, params, first, last);
  }
  FusionResult result;
  result.integrator = makeIntegrator(params, noise);
  std::optional<PoseRefiner> refiner;
  if (params.refine_poses == PoseRefinement::Icp) refiner.emplace(params.icp, params.min_depth_m, params.max_depth_m);
  Progress progress("fuse " + variantName(params.variant), last - first);
  for (size_t i = first; i < last; ++i) {
    DepthFrame frame;
    {
      StageTimer::Scope s(timer, "load");
      frame = seq.frame(i);
    }
    if (refiner) {
      StageTimer::Scope s(timer, "refine");
      frame.T_W_C = refiner->refine(result.integrator->volume(), frame, seq.intrinsics());
    }
    {
      StageTimer::Scope s(timer, "integrate");
      result.integrator->integrate(frame, seq.intrinsics());
    }
    ++result.frames_fused;
    progress.advance();
  }
  progress.finish();
  if (refiner) result.pose_corrections = refiner->corrections();
  spdlog::debug("fused {} frames with {}: {} blocks, {:.1f} MB", result.frames_fused, variantName(params.variant),
                result.integrator->allocatedVoxels() / kBlockVoxels, result.integrator->memoryBytes() / 1e6);
  return result;
}

}  // namespace probgrasp::fusion
