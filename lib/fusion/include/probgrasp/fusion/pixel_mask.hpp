#pragma once
// Which depth pixels a variant fuses, and why the others are not (issue 18 part 4).
//
// Frame preparation cuts a pixel for the first of these reasons that applies:
//   no_depth              the input has no measurement (0 or not finite): not a cut
//   below_min_depth       z < min_depth_m
//   beyond_max_depth      z > max_depth_m
//   no_normal             no local normal from the depth image (too few usable neighbours)
//   beyond_max_incidence  theta > max_incidence (thesis 3.3.2: 85 deg)
//   sigma_unusable        the noise model's sigma is not finite and positive (sensor variants only)
// With PixelMask::Own the count-weighted variants (bylow-*, traditional, open3d) cut only
// the depth range: they need no normal, so they fuse pixels the sensor-model variants
// drop (which also get no free-space marking there). PixelMask::Common cuts the union
// (depth range, no normal, beyond the max incidence) for every variant, so that all of
// them see the same input pixels.
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace probgrasp::fusion {

enum class PixelMask { Own, Common };

/// "own" | "common"; throws UsageError naming `field` otherwise.
PixelMask parsePixelMask(const std::string& text, const std::string& field);
std::string pixelMaskName(PixelMask m);

/// Pixel counts summed over the fused frames.
struct PixelCounts {
  std::uint64_t total = 0;  ///< pixels of the frames
  std::uint64_t no_depth = 0;
  std::uint64_t below_min_depth = 0, beyond_max_depth = 0;
  std::uint64_t no_normal = 0, beyond_max_incidence = 0, sigma_unusable = 0;
  /// The cuts (every reason but no_depth).
  std::uint64_t rejected() const {
    return below_min_depth + beyond_max_depth + no_normal + beyond_max_incidence + sigma_unusable;
  }
  /// Pixels fused: total - no_depth - rejected().
  std::uint64_t used() const { return total - no_depth - rejected(); }
  PixelCounts& operator+=(const PixelCounts& o);
  /// {"total", "used", "no_depth", "rejected_total", "rejected": {reason: count}}.
  nlohmann::json toJson() const;
};

}  // namespace probgrasp::fusion
