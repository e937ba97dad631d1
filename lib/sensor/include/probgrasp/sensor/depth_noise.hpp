#pragma once
// Applying a sensor noise model to an exact rendering: RenderedView (lib/geometry) ->
// noisy DepthImage, as a depth camera would deliver it. Per pixel, in this order:
//  1. no hit (exact depth 0) -> invalid (0);
//  2. incidence theta > max_incidence_rad (85 deg, thesis 3.3.2) -> invalid;
//  3. edge smearing ("mixed pixels", thesis 2.x / 5.x: "perspective depth discontinuities
//     where windowing effects smear the foreground and background depths together",
//     "smearing effects at depth disparities that never smear towards the camera"): a pixel
//     within `edges.width_px` of a depth discontinuity gets z = (1 - w) z_own + w z_other,
//     a mixture of the two depths along its own line of sight, w in [0, max_weight];
//  4. material dropouts (per material class: a base probability plus a specular lobe
//     around normal incidence where a glossy surface mirrors the projector into the camera);
//  5. Gaussian depth noise along the ray: z += s n, n ~ N(0, 1), with
//     s = sqrt(sigma(z, theta)^2 + tau_m(z)^2): the sensor model sigma(z, theta) of
//     noise_model.hpp plus the surface-dependent extra tau_m of the material class
//     (tau_m(z) = tau_abs_m + tau_rel * sigma(z, 0), added in quadrature);
//  6. depth outside [min_depth_m, max_depth_m] -> invalid; quantisation to the depth unit
//     (round to the nearest count; counts beyond 16 bits -> invalid).
// Randomness is counter-based: every pixel draws from its own stream derived from
// (seed, stream, pixel index), so the result is identical for any thread count and any
// image split. Units: metres, radians inside; the YAML file states units in its keys.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/image.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/rendered_view.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::sensor {

/// Surface-dependent noise of one material class (RenderedView::material indexes a table
/// of these).
struct MaterialNoise {
  std::string name;
  double tau_abs_m = 0.0;              ///< extra standard deviation [m], independent of depth
  double tau_rel = 0.0;                ///< extra standard deviation as a multiple of sigma(z, 0) [1]
  double dropout_prob = 0.0;           ///< probability that a pixel is invalid [0, 1]
  double specular_dropout_prob = 0.0;  ///< additional dropout probability at normal incidence [0, 1]
  double specular_lobe_rad = 0.1745;   ///< Gaussian width (in theta) of that specular lobe [rad]

  /// tau_m(z) [m] for a sensor model.
  double tau(const NoiseModel& model, double z_m) const;
  /// Dropout probability at incidence theta [rad], clamped to [0, 1].
  double dropout(double theta_rad) const;
};

/// Mixed pixels at depth discontinuities.
struct EdgeSmearParams {
  bool enabled = true;
  /// A neighbour is across a discontinuity when |z_nb - z| > jump_m + slope_factor * d *
  /// (z / f) * tan(min(theta, max_incidence)): more than the pixel's own surface slope
  /// predicts over d pixels (z/f is the pixel footprint).
  double jump_m = 0.002;
  double slope_factor = 2.0;
  int width_px = 1;          ///< pixels from the discontinuity that are affected (Chebyshev)
  double max_weight = 0.5;   ///< w ~ U(0, max_weight * (width_px - d + 1) / width_px)
  double probability = 1.0;  ///< probability that an affected pixel is mixed at all
};

struct DepthNoiseParams {
  bool gaussian = true;        ///< sensor noise sigma(z, theta) (step 5 without tau)
  bool material_noise = true;  ///< tau and dropouts of the materials (off: a "sprayed" surface)
  double max_incidence_rad = kMaxIncidenceRad;
  EdgeSmearParams edges;
  /// Stereo confidence threshold: pixels whose total sigma exceeds this are invalid
  /// (0 = off, the documented models as they are).
  double max_sigma_m = 0.0;
  double min_depth_m = 0.0;  ///< sensor range [m]; noisy depths outside are invalid
  double max_depth_m = std::numeric_limits<double>::infinity();
  bool quantize = true;                  ///< round to Intrinsics::depth_unit_m (counts beyond 65535 invalid)
  std::vector<MaterialNoise> materials;  ///< index = RenderedView::material

  /// Throws UsageError / DataError (naming `source` and the field) for negative
  /// probabilities, non-finite values and the like.
  void validate(const std::string& source) const;
};

nlohmann::json toJson(const DepthNoiseParams& p);

/// Reads the noise section (keys with units, see configs/synth/bin.yaml) of a YAML file:
/// keys `max_incidence_deg`, `max_sigma_m`, `min_depth_m`, `max_depth_m`, `quantize`,
/// `edge_smearing: {enabled, jump_m, slope_factor, width_px, max_weight, probability}`,
/// `materials: [{name, tau_abs_m, tau_rel, dropout_prob, specular_dropout_prob,
/// specular_lobe_deg}]`. Missing keys keep `defaults`. `node_path` is a dotted path to the
/// section ("" = the file's root). Throws DataError naming file and key.
DepthNoiseParams loadDepthNoiseParams(const std::string& yaml_path, const std::string& node_path = "",
                                      const DepthNoiseParams& defaults = {});

/// The noisy depth image of `view` (steps 1-6 above). `seed` and `stream` (e.g. the frame
/// index; different recordings use different streams) select the random numbers.
/// Throws DataError when a pixel's material index has no table entry while material
/// noise is on, or when the view's images disagree in size with `k`.
DepthImage applyDepthNoise(const RenderedView& view, const Intrinsics& k, const NoiseModel& model,
                           const DepthNoiseParams& params, std::uint64_t seed, std::uint64_t stream);

/// Pixels that step 3 treats as lying next to a discontinuity (1) or not (0), for tests
/// and visualisation; the distance d (1..width_px) to the nearest qualifying neighbour.
Image<std::uint8_t> edgeDistanceMap(const RenderedView& view, const Intrinsics& k, const DepthNoiseParams& params);

}  // namespace probgrasp::sensor
