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
  // Stratified elevation: one random value in each of n equal-width bands, the bands in
  // a random order; azimuths by the golden angle.
  std::vector<CameraView> views;
  for (const detail::SphereView& s : detail::stratifiedViews(n, rng, e0, e1, p.distance_min_m, p.distance_max_m)) {
    CameraView c;
    c.elevation_rad = s.angle_rad;
    c.azimuth_rad = s.azimuth_rad;
    c.distance_m = s.distance_m;
    c.T_W_C = detail::sphereCamera(look_at, std::cos(s.angle_rad), std::sin(s.angle_rad), s.azimuth_rad, s.distance_m);
    views.push_back(c);
  }
  return views;
}

}  // namespace probgrasp::synth
