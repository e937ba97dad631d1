#pragma once
// The fusion facade (thesis chapter 3): one integrator per variant behind one interface,
// surface extraction with per-point uncertainty, and fusing a whole sequence.
// Detailed storage types live in volume.hpp; callers outside lib/fusion need only this.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/fusion/pixel_mask.hpp"
#include "probgrasp/fusion/pose_refinement.hpp"
#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::sensor {
class NoiseModel;
}

namespace probgrasp::fusion {

enum class Variant {
  Proposed,     ///< Alg 2: sensor model sigma(z, theta) + online tau^2 (notes 1-3)
  SensorModel,  ///< eq 33-34: inverse-variance with the sensor model only
  BylowExp,     ///< eq 55 weights (note 6)
  BylowLin,
  BylowConst,
  Traditional,     ///< Newcombe / Open3D-style running average, psi >= -xi fused, t clamped to 1
  Open3D,          ///< the real Open3D 0.16 library (VoxelBlockGrid, CPU), when built
  Open3DScalable,  ///< Open3D's legacy ScalableTSDFVolume, when built
};

/// "proposed", "sensor-model", "bylow-exp", "bylow-lin", "bylow-const", "traditional",
/// "open3d", "open3d-scalable". Throws UsageError for an unknown name.
Variant parseVariant(const std::string& name);
std::string variantName(Variant v);
/// The seven variants of `--variants all` (CLI.md), open3d last; open3d only when built.
std::vector<Variant> allVariants();
bool variantAvailable(Variant v);
/// Whether the variant extracts with the sigma threshold (proposed, sensor-model) or W >= W_thr.
bool usesSigmaThreshold(Variant v);

struct FusionParams {
  Variant variant = Variant::Proposed;
  double voxel_size_m = 0.0005;               ///< Table 3 (ROBI): 0.5 mm
  double truncation_m = 0.0015;               ///< xi; Table 3: 1.5 mm
  std::optional<Eigen::AlignedBox3d> bounds;  ///< world box; empty = auto from frustums and depth range
  double tau0_sq = 0.8;                       ///< normalized units (note 2); Table 3
  double v0 = 0.8;                            ///< normalized units; Table 3
  double max_incidence_rad = 85.0 * 3.14159265358979323846 / 180.0;  ///< default; the sensor's when it states one
  double sigma_threshold = -1;  ///< extraction: sigma_i = sqrt(1/W_i) < this; < 0 = default (about three measurements)
  double weight_threshold = 3.0;                   ///< extraction W >= W_thr for bylow-*, traditional, open3d (note 6)
  double memory_limit_bytes = 8.0 * (1ull << 30);  ///< refuse volumes larger than this
  double min_depth_m = 0.05, max_depth_m = 3.0;    ///< depth range used (defaults; the sensor's when it states one)
  /// Where min_depth_m, max_depth_m and max_incidence_rad were given (a config file, a
  /// flag); empty = not given, so that withSensorLimits takes the sensor's (or keeps the default).
  struct LimitSources {
    std::string min_depth, max_depth, max_incidence;
  } limit_sources;
  /// own: each variant its own pixel cuts; common: the union for all (pixel_mask.hpp).
  PixelMask pixel_mask = PixelMask::Own;
  std::string sensor = "ensenso";  ///< noise model name (proposed, sensor-model)
  /// Block allocation: "sparse" (blocks allocated where a frame's band touches them),
  /// "dense" (every block up front; free-space marking then covers the whole frustum),
  /// "auto" (dense when the grid has at most dense_auto_max_voxels voxels).
  std::string allocation = "auto";
  double dense_auto_max_voxels = 4.0e6;
  /// Depth at which the default sigma threshold is evaluated [m] (see resolveSigmaThreshold).
  double reference_depth_m = 0.5;
  /// Incidence angle at which the default sigma threshold is evaluated [rad] (30 deg).
  double reference_incidence_rad = 30.0 * 3.14159265358979323846 / 180.0;
  /// Normal estimation: neighbours whose depth differs by more than this fraction of z are
  /// not used (depth discontinuity) [1].
  double normal_max_depth_jump_rel = 0.05;
  /// Normal estimation window: least-squares tangents over +-this many pixels per axis [px].
  int normal_radius_px = 3;
  /// Open3D peer: VoxelBlockGrid block capacity (blocks of 8^3), legacy volume unit [voxels].
  int open3d_block_count = 40000;
  int open3d_volume_unit_resolution = 16;
  /// Frame-to-model ICP on the reported poses in fuseSequence (thesis 2.2.4): none | icp.
  PoseRefinement refine_poses = PoseRefinement::None;
  IcpParams icp;
  nlohmann::json toJson() const;
};

/// Reads FusionParams keys from a JSON object (the YAML configs in configs/fusion are
/// converted to JSON): voxel_size_m, truncation_m, tau0_sq, v0, sigma_threshold,
/// weight_threshold, memory_limit_gb, min_depth_m, max_depth_m, max_incidence_deg (these
/// three also set limit_sources to `source`), pixel_mask (own|common), sensor, allocation,
/// reference_depth_m, bounds_m [x0,y0,z0,x1,y1,z1], refine_poses (none|icp), icp_iterations,
/// icp_max_distance_m, icp_max_normal_angle_deg, icp_min_inliers, icp_pixel_stride [px],
/// icp_normal_radius_px, icp_max_step_m, icp_max_step_deg. Unknown keys are a DataError naming `source`.
void applyFusionConfig(FusionParams& p, const nlohmann::json& j, const std::string& source);

/// `p` with the limits `noise` states (SensorLimits: depth range, max incidence) where `p`'s
/// limit_sources are empty; each limit's source becomes "sensor NAME", or "default" when
/// neither gives it. Throws UsageError naming FusionParams::max_depth_m when the range is empty.
/// makeIntegrator and fuseSequence apply it, so every caller gets the sensor's range.
FusionParams withSensorLimits(FusionParams p, const sensor::NoiseModel& noise);

/// The extraction sigma threshold (normalized units): params.sigma_threshold when >= 0, else
/// "about three measurements" (note 5) at the reference depth and incidence:
/// sqrt(var1 / 3) with var1 = max(tau0^2, 0) + s^2 (proposed) or s^2 (sensor-model),
/// s = sigma_z(reference_depth_m, reference_incidence_rad) / xi. (Head-on, the angular
/// term's weight is so large that oblique views of ROBI-like scenes never pass.)
double resolveSigmaThreshold(const FusionParams& p, const sensor::NoiseModel& noise);

/// A surface point from a zero crossing between two N6 neighbours (eq 53-54, note 5).
struct SurfacePoint {
  Eigen::Vector3f position;  ///< world [m]
  Eigen::Vector3f normal;    ///< unit TSDF gradient, pointing out of the surface
  float sigma;  ///< sigma_p = sqrt(1 / min(W1, W2)) in the variant's distance unit (normalized by xi for TSDF variants)
  float weight;  ///< min(W1, W2)
  float w1, w2;  ///< the two voxels' weights
};

struct ExtractionParams {
  /// Apply the variant's threshold (false = ME/WE mode: sigma_thr = inf, W_thr = 0; note 7).
  bool apply_threshold = true;
  std::optional<Eigen::AlignedBox3d> crop;  ///< only points inside
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Fuses one frame (depth in metres, T_W_C camera in world).
  virtual void integrate(const DepthFrame& frame, const Intrinsics& k) = 0;
  virtual std::vector<SurfacePoint> extractSurface(const ExtractionParams& p) const = 0;
  virtual size_t memoryBytes() const = 0;
  virtual size_t allocatedVoxels() const = 0;
  /// Resolved parameters (sigma_threshold resolved, bounds set).
  virtual const FusionParams& params() const = 0;
  /// The fused voxels (for the Open3D peer: converted from Open3D's storage on each call).
  virtual const TsdfVolume& volume() const = 0;
  /// The pixels of the frames integrated so far: fused, and cut per reason (pixel_mask.hpp).
  virtual const PixelCounts& pixelCounts() const = 0;
};

/// Eq 53-54 (note 5) on any volume: N6 pairs with a sign change, both measured, the
/// variant's threshold (sigma_i = sqrt(1/W_i) < sigma_threshold, or W_i >= weight_threshold),
/// linear interpolation, normal = normalized TSDF gradient interpolated with the same
/// weights. Output order is canonical (block order, then voxel, then axis x, y, z), the
/// same for any thread count.
std::vector<SurfacePoint> extractSurface(const TsdfVolume& vol, Variant variant, const FusionParams& fp,
                                         const ExtractionParams& p);

/// Makes the integrator for params.variant. Throws UsageError when the variant is not
/// available in this build or the parameters are inconsistent, DataError when the volume
/// would exceed params.memory_limit_bytes.
std::unique_ptr<Integrator> makeIntegrator(const FusionParams& params, const sensor::NoiseModel& noise);

/// Bounds that follow the observed surface: per axis the 0.5 % and 99.5 % quantiles of the
/// frames' valid back-projected depth points (every pixel, or every k-th so that at most
/// 4e6 are kept), grown by 5 % of that extent plus the truncation and one voxel per side.
/// Flying pixels and grazing-incidence outliers no longer set the box; geometry seen in
/// fewer than 0.5 % of the samples at an extreme can fall outside (give bounds then).
Eigen::AlignedBox3d autoBounds(const Sequence& seq, const FusionParams& params, size_t first = 0,
                               size_t last = static_cast<size_t>(-1));

struct FusionResult {
  std::unique_ptr<Integrator> integrator;
  size_t frames_fused = 0;
  /// Per fused frame when params.refine_poses != none: the correction applied to its pose.
  std::vector<FrameCorrection> pose_corrections;
};

/// Fuses frames [first, last) of a sequence (bounds resolved from params or autoBounds).
/// With refine_poses = icp each frame after the first is aligned with a ray cast of the
/// volume so far (PoseRefiner) and integrated at the refined pose.
/// Records "load", "refine" and "integrate" stages in `timer` when given; shows progress on a TTY.
FusionResult fuseSequence(const Sequence& seq, const FusionParams& params, const sensor::NoiseModel& noise,
                          StageTimer* timer = nullptr, size_t first = 0, size_t last = static_cast<size_t>(-1));

}  // namespace probgrasp::fusion
