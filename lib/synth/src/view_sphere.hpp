#pragma once
// Shared pieces of the view-sphere cameras of synth:bin and synth:tabletop
// (THESIS-NOTES note 9 conventions; the poses: core/look_at.hpp, image x along rising azimuth).
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/core/look_at.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/core/transform.hpp"

namespace probgrasp::synth::detail {

/// The indices 0..n-1 in a random order (Fisher-Yates on `rng`): one stratification band
/// per view, visited in random order.
inline std::vector<int> shuffledBands(int n, Rng& rng) {
  std::vector<int> band(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) band[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(band[i], band[static_cast<int>(uniform01(rng) * (i + 1))]);
  return band;
}

/// One view of a stratified view sphere: the polar or elevation angle, the azimuth, the
/// distance to the centre.
struct SphereView {
  double angle_rad, azimuth_rad, distance_m;
};

/// n views: phi0 ~ U[0, 2 pi), the n equal-width bands of [a0, a1] in a random order, then per
/// view one value in its band, the azimuth phi0 + i * 137.5 deg (golden angle, mod 2 pi) and a
/// distance ~ U[d_min, d_max] (drawn from `rng` in that order).
inline std::vector<SphereView> stratifiedViews(int n, Rng& rng, double a0, double a1, double d_min, double d_max) {
  constexpr double kPi = 3.14159265358979323846;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  const double phi0 = 2 * kPi * uniform01(rng);
  const std::vector<int> band = shuffledBands(n, rng);
  std::vector<SphereView> views;
  views.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    SphereView v;
    v.angle_rad = a0 + (a1 - a0) * (band[i] + uniform01(rng)) / n;
    v.azimuth_rad = std::fmod(phi0 + i * golden, 2 * kPi);
    v.distance_m = uniform(rng, d_min, d_max);
    views.push_back(v);
  }
  return views;
}

/// The camera at `distance_m` from `centre` in the unit direction (h cos phi, h sin phi, v)
/// (h, v: its horizontal and vertical parts), optical axis (+z) to the centre, image x-axis
/// along increasing azimuth (THESIS-NOTES 9).
inline Transform sphereCamera(const Eigen::Vector3d& centre, double h, double v, double azimuth_rad,
                              double distance_m) {
  const double cp = std::cos(azimuth_rad), sp = std::sin(azimuth_rad);
  const Eigen::Vector3d position = centre + distance_m * Eigen::Vector3d(h * cp, h * sp, v);
  return lookAtWithXAxis(position, centre, azimuthXAxis(azimuth_rad));
}

}  // namespace probgrasp::synth::detail
