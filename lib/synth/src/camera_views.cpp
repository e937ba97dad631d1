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

std::vector<CameraView> makeHandheldCameraPath(const BinSceneParams& p, const Eigen::Vector3d& look_at) {
  const int n = p.viewCount();
  Rng rng = makeRng(p.seed, kCameraStream + 2 + (p.fill == Fill::Full ? 0 : 1));
  // Hand shake: 3 sinusoids per axis for the centre and for the aim point.
  struct Wave {
    double f_hz, phase, amp_m;
  };
  std::vector<Wave> shake(18);
  for (auto& w : shake) w = {uniform(rng, 1.0, 4.0), 2 * kPi * uniform01(rng), 1.5e-3};
  auto wobble = [&](int first, double t) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 3; ++j) {
        const Wave& w = shake[first + 3 * a + j];
        d[a] += w.amp_m * std::sin(2 * kPi * w.f_hz * t + w.phase);
      }
    return d;
  };
  const double phi0 = 2 * kPi * uniform01(rng);
  std::vector<CameraView> views;
  double azimuth = phi0;
  for (int i = 0; i < n; ++i) {
    const double t = i / p.path_rate_hz;
    CameraView c;
    c.elevation_rad = (60.0 + 8.0 * std::sin(2 * kPi * t / 3.0)) * kPi / 180;
    c.distance_m = p.path_distance_m;
    c.azimuth_rad = std::fmod(azimuth, 2 * kPi);
    const double ce = std::cos(c.elevation_rad), se = std::sin(c.elevation_rad);
    const Eigen::Vector3d position =
        look_at + wobble(0, t) + c.distance_m * Eigen::Vector3d(ce * std::cos(azimuth), ce * std::sin(azimuth), se);
    // Optical axis at the shaken aim point; image x along increasing azimuth, made
    // orthogonal to it (the shake tilts the axis off the orbit's radial direction).
    const Eigen::Vector3d z = (look_at + wobble(9, t) - position).normalized();
    Eigen::Vector3d x(-std::sin(azimuth), std::cos(azimuth), 0.0);
    x = (x - x.dot(z) * z).normalized();
    c.T_W_C = Transform::Identity();
    c.T_W_C.linear().col(0) = x;
    c.T_W_C.linear().col(1) = z.cross(x);
    c.T_W_C.linear().col(2) = z;
    c.T_W_C.translation() = position;
    views.push_back(c);
    // Advance so that the horizontal orbit covers path_speed_mps / rate per frame.
    azimuth += p.path_speed_mps / p.path_rate_hz / (c.distance_m * ce);
  }
  return views;
}

}  // namespace probgrasp::synth
