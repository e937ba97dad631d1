// synth:tabletop cameras (hemisphere around the target, THESIS-NOTES 9) and generation:
// layout -> cameras -> exact renders (Embree) -> D435-model recording and the noise-free
// ground truth (sensor::applyDepthNoise with every noise term off: only the 85 deg
// incidence cut and the quantisation to the depth unit remain).
#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "probgrasp/core/progress.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"
#include "view_sphere.hpp"

namespace probgrasp::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kCameraStream = 0x63616D746162ULL;   // "camtab"
constexpr std::uint64_t kNoiseStream = 0x6E6F6973746162ULL;  // "noistab"
}  // namespace

std::vector<TabletopView> makeTabletopCameraViews(const TabletopParams& p, const Eigen::Vector3d& c) {
  const int n = p.views;
  Rng rng = makeRng(p.seed, kCameraStream);
  const double t0 = p.theta_min_deg * kPi / 180, t1 = p.theta_max_deg * kPi / 180;
  // Stratified theta: one value in each of n equal bands, bands in a random order.
  std::vector<TabletopView> views;
  views.reserve(static_cast<size_t>(n));
  for (const detail::SphereView& s : detail::stratifiedViews(n, rng, t0, t1, p.distance_min_m, p.distance_max_m)) {
    TabletopView v;
    v.theta_rad = s.angle_rad;
    v.phi_rad = s.azimuth_rad;
    v.distance_m = s.distance_m;
    v.T_W_C = detail::sphereCamera(c, std::sin(s.angle_rad), std::cos(s.angle_rad), s.azimuth_rad, s.distance_m);
    views.push_back(v);
  }
  return views;
}

io::RobiSceneData generateTabletopScene(const TabletopParams& p, TabletopLayout* layout_out,
                                        std::vector<DepthImage>* exact_depth) {
  TabletopLayout layout = makeTabletopLayout(p);
  const std::vector<TabletopView> views = makeTabletopCameraViews(p, layout.look_at);
  const Intrinsics k = p.intrinsics();
  const auto model = sensor::makeNoiseModel(p.sensor);

  geometry::Renderer renderer;
  for (const auto& f : layout.scene.fixtures) renderer.add({f.mesh.get(), f.T_W_O, -1, 0});
  for (const auto& o : layout.scene.objects) renderer.add({o.mesh.get(), o.T_W_O, o.id, 1});
  renderer.build();

  sensor::DepthNoiseParams noisy = p.noise;
  sensor::DepthNoiseParams exact = p.noise;
  exact.gaussian = false;
  exact.material_noise = false;
  exact.edges.enabled = false;
  exact.max_sigma_m = 0;
  const std::uint64_t seed = deriveSeed(p.seed, kNoiseStream);

  io::RobiSceneData data;
  data.object_name = "Tabletop";
  data.scene_number = 1;
  data.sensor = sensorFolder(p.sensor);
  data.intrinsics = k;
  data.category = p.object;
  data.scene = layout.scene;
  data.scene.name = "Tabletop/Scene_1";
  if (exact_depth) exact_depth->clear();
  RenderedView view;
  const int per_view = p.frames_per_view;
  const double dwell_s = p.dwellTime();
  // A sensor-rate scene (e.g. 16 x 30 frames) takes tens of seconds: a bar on a terminal.
  Progress progress("synth:tabletop frames", views.size() * static_cast<size_t>(per_view));
  for (size_t v = 0; v < views.size(); ++v) {
    renderer.renderInto(k, views[v].T_W_C, view, p.max_render_depth_m);
    // One exact frame per view: every frame of a view shares it (a static camera).
    const DepthImage exact_frame = sensor::applyDepthNoise(view, k, *model, exact, seed, v * per_view);
    for (int j = 0; j < per_view; ++j) {
      const size_t n = v * static_cast<size_t>(per_view) + static_cast<size_t>(j);
      DepthFrame f;
      f.index = static_cast<int>(n);
      f.timestamp_s = per_view == 1 ? static_cast<double>(v) * p.frame_period_s
                                    : static_cast<double>(v) * dwell_s + j / p.sensor_rate_hz;
      f.T_W_C = views[v].T_W_C;
      f.source = per_view == 1 ? fmt::format("{} view {}", canonicalTabletopSpec(p), v)
                               : fmt::format("{} view {} frame {}", canonicalTabletopSpec(p), v, j);
      DepthFrame g = f;
      f.depth = sensor::applyDepthNoise(view, k, *model, noisy, seed, n);
      g.depth = exact_frame;
      g.source += " (noise-free ground truth)";
      data.frames.push_back(std::move(f));
      data.gt_frames.push_back(std::move(g));
      progress.advance();
    }
    if (exact_depth) exact_depth->push_back(view.depth);
  }
  spdlog::debug("synth:tabletop: {} objects, {} views, {} triangles", data.scene.objects.size(), views.size(),
                renderer.triangleCount());
  if (layout_out) *layout_out = std::move(layout);
  return data;
}

}  // namespace probgrasp::synth
