// makeIntegrator, autoBounds and fuseSequence: the facade over the integrators.
#include "probgrasp/fusion/fusion.hpp"

#include <cmath>

#include <spdlog/spdlog.h>

#include "open3d/open3d_peer.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/progress.hpp"
#include "tsdf_integrator.hpp"

namespace probgrasp::fusion {

std::unique_ptr<Integrator> makeIntegrator(const FusionParams& params, const sensor::NoiseModel& noise) {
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
  Eigen::AlignedBox3d box;
  const Intrinsics& k = seq.intrinsics();
  for (size_t i = first; i < last; ++i) {
    const DepthFrame f = seq.frame(i);
    const Eigen::Matrix3d R = f.T_W_C.linear();
    const Eigen::Vector3d t = f.T_W_C.translation();
    for (int v = 0; v < f.depth.height(); ++v)
      for (int u = 0; u < f.depth.width(); ++u) {
        const double z = f.depth(u, v);
        if (!(z >= params.min_depth_m && z <= params.max_depth_m)) continue;
        box.extend(R * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z) + t);
      }
  }
  if (box.isEmpty())
    throwDataError(seq.metadata().spec, "depth", "no valid depth pixel in the selected frames: cannot choose bounds");
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(params.truncation_m + params.voxel_size_m);
  return {box.min() - pad, box.max() + pad};
}

FusionResult fuseSequence(const Sequence& seq, const FusionParams& params_in, const sensor::NoiseModel& noise,
                          StageTimer* timer, size_t first, size_t last) {
  if (seq.size() == 0) throwDataError(seq.metadata().spec, "frames", "the sequence has no frames (nothing to fuse)");
  last = std::min(last, seq.size());
  if (first >= last)
    throwUsageError("fuseSequence::frames",
                    "the frame range is empty (the sequence has " + std::to_string(seq.size()) + " frames)");
  FusionParams params = params_in;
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
