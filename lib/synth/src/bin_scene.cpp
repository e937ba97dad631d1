// generateBinScene: layout -> cameras -> exact renders (Embree) -> noisy and sprayed
// recordings (sensor::applyDepthNoise).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "probgrasp/core/random.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "probgrasp/synth/pose_drift.hpp"
#include "probgrasp/synth/synth.hpp"

namespace probgrasp::synth {
namespace {
constexpr std::uint64_t kNoiseStream = 0x6E6F697365ULL;    // "noise"
constexpr std::uint64_t kPoseDriftStream = 0x706F7365ULL;  // "pose"
}  // namespace

std::string sensorFolder(const std::string& sensor) {
  if (sensor == "ensenso") return "Ensenso";
  if (sensor == "d435") return "RealSense";
  if (sensor == "kinect") return "Kinect";
  if (sensor == "constant") return "Constant";
  return sensor;
}

io::RobiSceneData generateBinScene(const BinSceneParams& p, std::vector<DepthImage>* exact_depth) {
  const BinLayout layout = makeBinLayout(p);
  const std::vector<CameraView> views =
      p.handheld ? makeHandheldCameraPath(p, layout.look_at) : makeBinCameraViews(p, layout.look_at);
  const Intrinsics k = p.intrinsics();
  const auto model = sensor::makeNoiseModel(p.sensor);

  geometry::Renderer renderer;
  for (const auto& f : layout.scene.fixtures) renderer.add({f.mesh.get(), f.T_W_O, -1, 0});
  for (const auto& o : layout.scene.objects) renderer.add({o.mesh.get(), o.T_W_O, o.id, static_cast<int>(p.material)});
  renderer.build();

  sensor::DepthNoiseParams noisy = p.noise;
  noisy.material_noise = true;
  sensor::DepthNoiseParams sprayed = p.noise;
  sprayed.material_noise = false;  // ROBI's GT: the same poses after a scanning spray
  const std::uint64_t seed = deriveSeed(p.seed, kNoiseStream + (p.fill == Fill::Full ? 0 : 1));

  io::RobiSceneData data;
  std::string name = toString(p.material);
  name[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
  data.object_name = name;
  data.scene_number = p.fill == Fill::Full ? 1 : 2;
  data.sensor = sensorFolder(p.sensor);
  data.intrinsics = k;
  data.category = toString(p.material);
  data.scene = layout.scene;
  data.scene.name = fmt::format("{}/Scene_{}", data.object_name, data.scene_number);
  if (exact_depth) exact_depth->clear();
  PoseDriftParams drift;
  drift.max_translation_m = p.pose_error_mm * 1e-3;
  drift.max_rotation_rad = p.pose_error_deg * 3.14159265358979323846 / 180.0;
  drift.seed = deriveSeed(p.seed, kPoseDriftStream + (p.fill == Fill::Full ? 0 : 1));
  for (size_t i = 0; i < views.size(); ++i) {
    const RenderedView view = renderer.render(k, views[i].T_W_C, p.max_render_depth_m);
    DepthFrame f;
    f.index = static_cast<int>(i);
    f.timestamp_s = p.handheld ? static_cast<double>(i) / p.path_rate_hz : static_cast<double>(i);
    f.T_W_C = views[i].T_W_C;
    f.source = fmt::format("{} view {}", canonicalBinSpec(p), i);
    DepthFrame g = f;  // the sprayed ground truth keeps the exact pose
    f.T_W_C = applyPoseError(views[i].T_W_C, poseDrift(drift, i, views.size()));
    f.depth = sensor::applyDepthNoise(view, k, *model, noisy, seed, 2 * i);
    g.depth = sensor::applyDepthNoise(view, k, *model, sprayed, seed, 2 * i + 1);
    g.source += " (sprayed ground truth)";
    data.frames.push_back(std::move(f));
    data.gt_frames.push_back(std::move(g));
    if (exact_depth) exact_depth->push_back(view.depth);
  }
  spdlog::debug("synth:bin: {} objects, {} views, {} triangles", data.scene.objects.size(), views.size(),
                renderer.triangleCount());
  return data;
}

io::RobiSceneData generateBinScene(const BinSceneParams& p) { return generateBinScene(p, nullptr); }

}  // namespace probgrasp::synth
