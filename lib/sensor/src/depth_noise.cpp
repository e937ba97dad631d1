#include "probgrasp/sensor/depth_noise.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/random.hpp"

namespace probgrasp::sensor {
namespace {

constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ULL;
constexpr double kTwoPi = 6.283185307179586476925;
constexpr std::int64_t kMaxCount = 65535;  // 16-bit depth images

// Counter-based random numbers of one pixel: draw `slot` is the slot-th output of a
// SplitMix64 sequence started at the pixel's key, so every pixel (and every quantity of a
// pixel) has a fixed value regardless of evaluation order or threads.
class PixelRandom {
 public:
  explicit PixelRandom(std::uint64_t key) : key_(key) {}
  double uniform(std::uint64_t slot) const {
    return static_cast<double>(splitmix64(key_ + slot * kGolden) >> 11) * 0x1.0p-53;
  }
  /// Standard normal by Box-Muller from slots `slot` and `slot + 1` (as core/random.hpp).
  double normal(std::uint64_t slot) const {
    double u1 = uniform(slot);
    if (u1 <= 0.0) u1 = 0x1.0p-53;
    const double u2 = uniform(slot + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::uint64_t key_;
};

enum Slot : std::uint64_t { kEdgeChance = 0, kEdgeWeight = 1, kDropout = 2, kNoise = 3 /* and 4 */ };

void checkSize(const RenderedView& view, const Intrinsics& k) {
  const int w = k.width, h = k.height;
  auto same = [&](int iw, int ih) { return iw == w && ih == h; };
  if (!same(view.depth.width(), view.depth.height()))
    throwDataError("rendered view", "depth", "size differs from the intrinsics");
  if (!same(view.incidence_rad.width(), view.incidence_rad.height()))
    throwDataError("rendered view", "incidence_rad", "size differs from the intrinsics");
  if (!same(view.material.width(), view.material.height()))
    throwDataError("rendered view", "material", "size differs from the intrinsics");
}

struct EdgeHit {
  int distance = 0;      // 0 = no discontinuity in reach
  double other_z = 0.0;  // exact depth across the discontinuity
};

// Step 3's neighbour search: nearest (Chebyshev) neighbour across a discontinuity; ties
// broken by the larger jump, then by scan order.
EdgeHit findEdge(const RenderedView& view, const Intrinsics& k, const DepthNoiseParams& p, int u, int v) {
  EdgeHit best;
  const EdgeSmearParams& e = p.edges;
  const double z = view.depth(u, v);
  const double theta = std::min(static_cast<double>(view.incidence_rad(u, v)), p.max_incidence_rad);
  const double slope_per_px = (z / std::min(k.fx, k.fy)) * std::tan(theta);
  double best_jump = 0.0;
  for (int dv = -e.width_px; dv <= e.width_px; ++dv) {
    for (int du = -e.width_px; du <= e.width_px; ++du) {
      if (du == 0 && dv == 0) continue;
      const int uu = u + du, vv = v + dv;
      if (!view.depth.contains(uu, vv)) continue;
      const double zn = view.depth(uu, vv);
      if (zn <= 0.0) continue;
      const int d = std::max(std::abs(du), std::abs(dv));
      const double jump = std::abs(zn - z);
      if (jump <= e.jump_m + e.slope_factor * d * slope_per_px) continue;
      if (best.distance == 0 || d < best.distance || (d == best.distance && jump > best_jump)) {
        best.distance = d;
        best.other_z = zn;
        best_jump = jump;
      }
    }
  }
  return best;
}

void requireFinite(const std::string& source, const std::string& field, double v) {
  if (!std::isfinite(v)) throwDataError(source, field, "must be finite");
}
void requireProbability(const std::string& source, const std::string& field, double v) {
  if (!(v >= 0.0 && v <= 1.0)) throwDataError(source, field, "must be a probability in [0, 1]");
}
void requireNonNegative(const std::string& source, const std::string& field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) throwDataError(source, field, "must be finite and >= 0");
}

}  // namespace

double MaterialNoise::tau(const NoiseModel& model, double z_m) const {
  return tau_abs_m + (tau_rel != 0.0 ? tau_rel * model.sigma(z_m, 0.0) : 0.0);
}

double MaterialNoise::dropout(double theta_rad) const {
  double p = dropout_prob;
  if (specular_dropout_prob > 0.0 && specular_lobe_rad > 0.0) {
    const double x = theta_rad / specular_lobe_rad;
    p += specular_dropout_prob * std::exp(-0.5 * x * x);
  }
  return std::clamp(p, 0.0, 1.0);
}

void DepthNoiseParams::validate(const std::string& source) const {
  if (!(max_incidence_rad > 0.0 && max_incidence_rad < 1.5707963267948966))
    throwDataError(source, "max_incidence_deg", "must lie in (0, 90) deg");
  requireNonNegative(source, "max_sigma_m", max_sigma_m);
  requireNonNegative(source, "min_depth_m", min_depth_m);
  if (!(max_depth_m > min_depth_m)) throwDataError(source, "max_depth_m", "must exceed min_depth_m");
  requireNonNegative(source, "edge_smearing.jump_m", edges.jump_m);
  requireNonNegative(source, "edge_smearing.slope_factor", edges.slope_factor);
  if (edges.width_px < 1 || edges.width_px > 16)
    throwDataError(source, "edge_smearing.width_px", "must lie in [1, 16]");
  requireProbability(source, "edge_smearing.max_weight", edges.max_weight);
  requireProbability(source, "edge_smearing.probability", edges.probability);
  for (size_t i = 0; i < materials.size(); ++i) {
    const MaterialNoise& m = materials[i];
    const std::string f = "materials[" + std::to_string(i) + "].";
    requireNonNegative(source, f + "tau_abs_m", m.tau_abs_m);
    requireNonNegative(source, f + "tau_rel", m.tau_rel);
    requireProbability(source, f + "dropout_prob", m.dropout_prob);
    requireProbability(source, f + "specular_dropout_prob", m.specular_dropout_prob);
    requireNonNegative(source, f + "specular_lobe_deg", m.specular_lobe_rad);
    requireFinite(source, f + "specular_lobe_deg", m.specular_lobe_rad);
  }
}

DepthImage applyDepthNoise(const RenderedView& view, const Intrinsics& k, const NoiseModel& model,
                           const DepthNoiseParams& p, std::uint64_t seed, std::uint64_t stream) {
  checkSize(view, k);
  p.validate("depth noise parameters");
  if (p.quantize && !(k.depth_unit_m > 0.0)) throwDataError("intrinsics", "depth_unit_m", "must be positive");
  const int w = k.width, h = k.height;
  DepthImage out(w, h, 0.0f);
  const std::uint64_t frame_key = deriveSeed(seed, stream);
  const double unit = k.depth_unit_m;

  parallelForChunks(static_cast<size_t>(h), 16, [&](size_t v0, size_t v1) {
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v) {
      for (int u = 0; u < w; ++u) {
        const double z_exact = view.depth(u, v);
        if (!(z_exact > 0.0)) continue;  // 1. no hit
        const double theta = view.incidence_rad(u, v);
        if (!(theta <= p.max_incidence_rad)) continue;  // 2. grazing
        const std::uint64_t pixel = static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(w) + u;
        const PixelRandom rnd(deriveSeed(frame_key, pixel));

        double z = z_exact;  // 3. mixed pixels
        if (p.edges.enabled && p.edges.max_weight > 0.0) {
          const EdgeHit edge = findEdge(view, k, p, u, v);
          if (edge.distance > 0 && rnd.uniform(kEdgeChance) < p.edges.probability) {
            const double reach = static_cast<double>(p.edges.width_px - edge.distance + 1) / p.edges.width_px;
            const double wgt = rnd.uniform(kEdgeWeight) * p.edges.max_weight * reach;
            z = (1.0 - wgt) * z_exact + wgt * edge.other_z;
          }
        }

        double tau = 0.0;
        if (p.material_noise) {
          const int m = view.material(u, v);
          if (m < 0 || static_cast<size_t>(m) >= p.materials.size())
            throwDataError("rendered view", "material",
                           "pixel (" + std::to_string(u) + ", " + std::to_string(v) + ") has material index " +
                               std::to_string(m) + " but the table has " + std::to_string(p.materials.size()) +
                               " entries");
          const MaterialNoise& mat = p.materials[static_cast<size_t>(m)];
          if (rnd.uniform(kDropout) < mat.dropout(theta)) continue;  // 4. dropout
          tau = mat.tau(model, z);
        }

        const double sigma = p.gaussian ? model.sigma(z, theta) : 0.0;  // 5. Gaussian
        const double s = std::sqrt(sigma * sigma + tau * tau);
        if (p.max_sigma_m > 0.0 && s > p.max_sigma_m) continue;
        if (s > 0.0) z += s * rnd.normal(kNoise);

        if (!(z >= p.min_depth_m && z <= p.max_depth_m) || !(z > 0.0)) continue;  // 6. range
        if (p.quantize) {
          const double counts = std::nearbyint(z / unit);
          if (counts < 1.0 || counts > static_cast<double>(kMaxCount)) continue;
          z = counts * unit;
        }
        out(u, v) = static_cast<float>(z);
      }
    }
  });
  return out;
}

Image<std::uint8_t> edgeDistanceMap(const RenderedView& view, const Intrinsics& k, const DepthNoiseParams& p) {
  checkSize(view, k);
  Image<std::uint8_t> out(k.width, k.height, 0);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (view.depth(u, v) > 0.0f) out(u, v) = static_cast<std::uint8_t>(findEdge(view, k, p, u, v).distance);
  return out;
}

}  // namespace probgrasp::sensor
