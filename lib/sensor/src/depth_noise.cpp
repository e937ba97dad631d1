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
// A lower bound of std::tan(theta) for theta in [0, pi/2): the first four terms of its
// Taylor series (all coefficients are positive), shrunk by 1e-12 for the rounding of the
// terms and of std::tan itself (within an ulp). 2.5 % below tan at 50 deg, 3 % at 60 deg.
double tanLowerBound(double theta) {
  const double t2 = theta * theta;
  return theta * (1.0 + t2 * (1.0 / 3.0 + t2 * (2.0 / 15.0 + t2 * (17.0 / 315.0)))) * (1.0 - 1e-12);
}

// True when no valid neighbour within the window can qualify as a discontinuity: each is
// tested against the threshold with a lower bound of the slope instead of tan(theta),
// which is safe because IEEE multiplication and addition are monotone (a smaller slope
// never gives a larger threshold). Most pixels of a frame end here without a tan; the
// window's rows are read without bounds checks, so only interior pixels take this path.
inline bool smoothAround(const RenderedView& view, const Intrinsics& k, const EdgeSmearParams& e, int u, int v,
                         double z, double theta) {
  const int r = e.width_px;
  if (u < r || v < r || u + r >= view.depth.width() || v + r >= view.depth.height()) return false;
  const double slope_low = (z / std::min(k.fx, k.fy)) * tanLowerBound(theta);
  double threshold[17];  // per Chebyshev distance d <= width_px <= 16, as findEdge forms it
  for (int d = 0; d <= r; ++d) threshold[d] = e.jump_m + e.slope_factor * d * slope_low;
  bool rough = false;
  for (int dv = -r; dv <= r; ++dv) {
    const float* row = &view.depth(u - r, v + dv);
    for (int du = -r; du <= r; ++du) {
      const double zn = row[du + r];
      rough |= zn > 0.0 && std::abs(zn - z) > threshold[std::max(std::abs(du), std::abs(dv))];
    }
  }
  return !rough;
}

// Per column u of row v, the largest and smallest valid depth (> 0) of rows v - r .. v + r
// (inside the image): with them the window of a pixel is rejected in O(1) per pixel. The
// rejection is exact: fl(zn - z) is monotone in zn, so no valid neighbour differs from z
// by more than t exactly when neither max - z nor z - min does; and t = the distance-1
// threshold is the smallest of the window (the slope term grows with d).
void columnExtremes(const DepthImage& depth, int v, int r, std::vector<float>& hi, std::vector<float>& lo) {
  const int w = depth.width();
  std::fill(hi.begin(), hi.end(), 0.0f);
  std::fill(lo.begin(), lo.end(), std::numeric_limits<float>::infinity());
  for (int vv = std::max(0, v - r); vv <= std::min(depth.height() - 1, v + r); ++vv) {
    const float* row = &depth(0, vv);
    for (int u = 0; u < w; ++u) {
      const float z = row[u];
      if (z > 0.0f) {
        hi[static_cast<size_t>(u)] = std::max(hi[static_cast<size_t>(u)], z);
        lo[static_cast<size_t>(u)] = std::min(lo[static_cast<size_t>(u)], z);
      }
    }
  }
}

EdgeHit findEdge(const RenderedView& view, const Intrinsics& k, const DepthNoiseParams& p, int u, int v) {
  EdgeHit best;
  const EdgeSmearParams& e = p.edges;
  const double z = view.depth(u, v);
  const double theta = std::min(static_cast<double>(view.incidence_rad(u, v)), p.max_incidence_rad);
  if (theta >= 0.0 && smoothAround(view, k, e, u, v, z, theta)) return best;
  // The slope term is >= 0 for theta in [0, pi/2), so a jump <= jump_m never qualifies and
  // tan (the costliest call of the search) is evaluated only for a larger jump, once.
  const bool slope_nonnegative = theta >= 0.0;
  bool have_slope = !slope_nonnegative;
  double slope_per_px = have_slope ? (z / std::min(k.fx, k.fy)) * std::tan(theta) : 0.0;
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
      if (slope_nonnegative && jump <= e.jump_m) continue;
      if (!have_slope) {
        slope_per_px = (z / std::min(k.fx, k.fy)) * std::tan(theta);
        have_slope = true;
      }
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

  // Each row in two passes with the same per-pixel arithmetic as one pass: steps 1-4 and
  // tau per pixel, then the sensor sigma of the row's surviving pixels in one sigmaBatch
  // call (bit for bit sigma(), 2 pixels per SSE2 instruction for the built-in models),
  // then steps 5-6. A material whose dropout probability is 0 draws no number for step 4
  // (no draw could pass), so the numbers drawn are those of the one-pass loop.
  std::vector<char> may_drop(p.materials.size());
  for (size_t m = 0; m < p.materials.size(); ++m)
    may_drop[m] = p.materials[m].dropout_prob > 0.0 || p.materials[m].specular_dropout_prob > 0.0;
  const bool edges = p.edges.enabled && p.edges.max_weight > 0.0;
  parallelForChunks(static_cast<size_t>(h), 16, [&](size_t v0, size_t v1) {
    std::vector<int> us(static_cast<size_t>(w));
    std::vector<double> zs(static_cast<size_t>(w)), thetas(zs.size()), taus(zs.size()), sigmas(zs.size());
    std::vector<std::uint64_t> keys(zs.size());
    std::vector<float> col_hi(zs.size()), col_lo(zs.size());
    const int r = p.edges.width_px;
    // Step 3's fast rejection of interior pixels (findEdge decides the rest exactly).
    auto windowSmooth = [&](int u, double z0, double theta) {
      if (u < r || u + r >= w || !(theta >= 0.0)) return false;
      const double th = std::min(theta, p.max_incidence_rad);
      const double threshold =
          p.edges.jump_m + p.edges.slope_factor * 1 * ((z0 / std::min(k.fx, k.fy)) * tanLowerBound(th));
      float hi = 0.0f, lo = std::numeric_limits<float>::infinity();
      for (int i = u - r; i <= u + r; ++i) {
        hi = std::max(hi, col_hi[static_cast<size_t>(i)]);
        lo = std::min(lo, col_lo[static_cast<size_t>(i)]);
      }
      return !(static_cast<double>(hi) - z0 > threshold) && !(z0 - static_cast<double>(lo) > threshold);
    };
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v) {
      size_t n = 0;
      if (edges) columnExtremes(view.depth, v, r, col_hi, col_lo);
      for (int u = 0; u < w; ++u) {
        const double z_exact = view.depth(u, v);
        if (!(z_exact > 0.0)) continue;  // 1. no hit
        const double theta = view.incidence_rad(u, v);
        if (!(theta <= p.max_incidence_rad)) continue;  // 2. grazing
        const std::uint64_t pixel = static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(w) + u;
        const std::uint64_t key = deriveSeed(frame_key, pixel);
        const PixelRandom rnd(key);

        double z = z_exact;  // 3. mixed pixels
        if (edges && !windowSmooth(u, z_exact, theta)) {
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
          if (may_drop[static_cast<size_t>(m)] && rnd.uniform(kDropout) < mat.dropout(theta)) continue;  // 4.
          tau = mat.tau(model, z);
        }
        us[n] = u;
        zs[n] = z;
        thetas[n] = theta;
        taus[n] = tau;
        keys[n] = key;
        ++n;
      }
      if (p.gaussian)  // 5. Gaussian
        model.sigmaBatch(zs.data(), thetas.data(), n, sigmas.data());
      else
        std::fill_n(sigmas.begin(), n, 0.0);
      for (size_t i = 0; i < n; ++i) {
        double z = zs[i];
        const double sigma = sigmas[i], tau = taus[i];
        const double s = std::sqrt(sigma * sigma + tau * tau);
        if (p.max_sigma_m > 0.0 && s > p.max_sigma_m) continue;
        if (s > 0.0) z += s * PixelRandom(keys[i]).normal(kNoise);

        if (!(z >= p.min_depth_m && z <= p.max_depth_m) || !(z > 0.0)) continue;  // 6. range
        if (p.quantize) {
          const double counts = std::nearbyint(z / unit);
          if (counts < 1.0 || counts > static_cast<double>(kMaxCount)) continue;
          z = counts * unit;
        }
        out(us[i], v) = static_cast<float>(z);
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
