// Camera poses on the view sphere around the bin (ROBI: "poses on a view sphere centered
// on the box, from approximately 45 deg to 90 deg of elevation with different distances").
#include <cmath>
#include <utility>
#include <vector>

#include "probgrasp/core/random.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "view_sphere.hpp"

namespace probgrasp::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kCameraStream = 0x63616D657261ULL;  // "camera"
}  // namespace

std::vector<CameraView> makeBinCameraViews(const BinSceneParams& p, const Eigen::Vector3d& look_at) {
  const int n = p.viewCount();
  Rng rng = makeRng(p.seed, kCameraStream + (p.fill == Fill::Full ? 0 : 1));
  const double e0 = p.elevation_min_deg * kPi / 180, e1 = p.elevation_max_deg * kPi / 180;
  const double golden = kPi * (3.0 - std::sqrt(5.0));  // 137.5 deg
  const double phi0 = 2 * kPi * uniform01(rng);
  // Stratified elevation: one random value in each of n equal-width bands, the bands in
  // a random order (Fisher-Yates on the scene's stream).
  const std::vector<int> band = detail::shuffledBands(n, rng);
  std::vector<CameraView> views;
  for (int i = 0; i < n; ++i) {
    CameraView c;
    c.elevation_rad = e0 + (e1 - e0) * (band[i] + uniform01(rng)) / n;
    c.azimuth_rad = std::fmod(phi0 + i * golden, 2 * kPi);
    c.distance_m = uniform(rng, p.distance_min_m, p.distance_max_m);
    const double ce = std::cos(c.elevation_rad), se = std::sin(c.elevation_rad);
    const double cp = std::cos(c.azimuth_rad), sp = std::sin(c.azimuth_rad);
    const Eigen::Vector3d position = look_at + c.distance_m * Eigen::Vector3d(ce * cp, ce * sp, se);
    // Optical axis towards the centre, image x along increasing azimuth (THESIS-NOTES 9).
    c.T_W_C = detail::cameraLookingAt(position, look_at, c.azimuth_rad);
    views.push_back(c);
  }
  return views;
}

}  // namespace probgrasp::synth
