#include "list_sequence.hpp"

#include <opencv2/imgcodecs.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/depth_png.hpp"

namespace probgrasp::io::detail {

DepthFrame PngListSequence::frame(size_t i) const {
  if (i >= frames_.size())
    throwDataError(meta_.spec, "frame",
                   "index " + std::to_string(i) + " out of range (" + std::to_string(frames_.size()) + " frames)");
  DepthFrame f;
  f.index = static_cast<int>(i);
  f.timestamp_s = frames_[i].timestamp_s;
  f.T_W_C = frames_[i].T_W_C;
  f.source = frames_[i].png.string();
  f.depth = readDepthPng(f.source, k_.depth_unit_m, k_.width, k_.height);
  if (invalid_count_ > 0) {
    const float marker = static_cast<float>(static_cast<double>(invalid_count_) * k_.depth_unit_m);
    for (float& d : f.depth.pixels())
      if (d == marker) d = 0.0f;
  }
  return f;
}

std::pair<int, int> pngSize(const std::filesystem::path& png) {
  // Any unit works for the size; readDepthPng also checks bit depth and channels.
  const DepthImage d = readDepthPng(png.string(), 1.0);
  return {d.width(), d.height()};
}

bool intrinsicsFromSpec(const DatasetSpec& spec, Intrinsics& k) {
  const int given = spec.has("fx") + spec.has("fy") + spec.has("cx") + spec.has("cy");
  if (given == 0) return false;
  if (given != 4) throw UsageError("dataset spec '" + spec.text + "': give all of fx, fy, cx, cy [px] or none");
  k.fx = spec.getDouble("fx", 0);
  k.fy = spec.getDouble("fy", 0);
  k.cx = spec.getDouble("cx", 0);
  k.cy = spec.getDouble("cy", 0);
  if (k.fx <= 0 || k.fy <= 0)
    throw UsageError("dataset spec '" + spec.text + "': fx, fy: focal lengths must be positive [px]");
  return true;
}

}  // namespace probgrasp::io::detail
