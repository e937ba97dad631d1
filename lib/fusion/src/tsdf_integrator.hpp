#pragma once
// The six own TSDF variants behind the Integrator interface (see tsdf_integrator.cpp).
#include <memory>
#include <vector>

#include "frame_prep.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::fusion::detail {

class TsdfIntegrator : public Integrator {
 public:
  /// params.bounds must be set. Keeps a pointer to `noise` (it must outlive integrate()).
  TsdfIntegrator(const FusionParams& params, const sensor::NoiseModel& noise);
  void integrate(const DepthFrame& frame, const Intrinsics& k) override;
  std::vector<SurfacePoint> extractSurface(const ExtractionParams& p) const override;
  size_t memoryBytes() const override { return volume_->memoryBytes() + stamp_.size() * sizeof(uint32_t); }
  size_t allocatedVoxels() const override { return volume_->allocatedVoxels(); }
  const FusionParams& params() const override { return params_; }
  const TsdfVolume& volume() const override { return *volume_; }
  const PixelCounts& pixelCounts() const override { return counts_; }

 private:
  std::vector<int32_t> touchedBlocks(const PreparedFrame& f, const Intrinsics& k, const Transform& T_W_C);
  FusionParams params_;
  const sensor::NoiseModel* noise_;
  std::unique_ptr<TsdfVolume> volume_;
  std::vector<uint32_t> stamp_;
  PreparedFrame prepared_;                   ///< per-frame buffers, reused
  std::vector<std::vector<int64_t>> found_;  ///< touched blocks per row chunk, reused
  uint32_t frame_stamp_ = 0;
  size_t frames_ = 0;
  PixelCounts counts_;
};

}  // namespace probgrasp::fusion::detail
