// BinSceneParams: defaults (the documented material table), validation, JSON, YAML and
// the spec parameters of `synth:bin`.
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "yaml_reader.hpp"

namespace probgrasp::synth {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

sensor::MaterialNoise makeMaterial(const char* name, double tau_rel, double dropout, double specular, double lobe_deg) {
  sensor::MaterialNoise m;
  m.name = name;
  m.tau_rel = tau_rel;
  m.dropout_prob = dropout;
  m.specular_dropout_prob = specular;
  m.specular_lobe_rad = lobe_deg * kDeg;
  return m;
}

}  // namespace

std::string toString(Fill f) { return f == Fill::Full ? "full" : "low"; }
std::string toString(MaterialClass m) {
  switch (m) {
    case MaterialClass::Matte:
      return "matte";
    case MaterialClass::Glossy:
      return "glossy";
    case MaterialClass::Chrome:
      return "chrome";
  }
  return "?";
}
std::string toString(SettleMethod s) { return s == SettleMethod::Bullet ? "bullet" : "reject"; }

// The material table. Surface noise tau_m = tau_rel * sigma(z, 0) is added in quadrature
// to the sensor's sigma(z, theta). Thesis Table 2 (section 3.2.4) lists D435 standard
// deviations at 1.5 m per material from two studies; absolute values differ between
// setups (and from any sensor model), but the ratio between materials measured with one
// sensor at one distance does not depend on the setup. We therefore carry over the excess
// noise relative to the most diffuse material of the same study, in quadrature:
//   tau_rel = sqrt(sigma_material^2 - sigma_base^2) / sigma_base
//  - matte  (paper, black plastic 3 mm vs textiles/foam 2 mm, Halmetschlager-Funek 2019):
//           sqrt(9 - 4) / 2 = 1.118
//  - glossy (plastic 15 mm vs cement 8 mm, W. Kim et al. 2023): sqrt(225 - 64) / 8 = 1.586
//  - chrome (aluminium 12 mm vs textiles/foam 2 mm, Halmetschlager-Funek 2019):
//           sqrt(144 - 4) / 2 = 5.916
// The sprayed ground truth corresponds to the base material (tau = 0). Dropouts are not
// quantified in the thesis; the values below are assumptions (documented in
// datasets/synth.md): none on matte parts, a few per cent plus a specular lobe around
// normal incidence (projector mirrored into the camera) on glossy and chrome parts, as in
// the holes of the natural chrome-screw recording of thesis Fig 25. Index 0 is the bin
// (a matte plastic box).
sensor::DepthNoiseParams BinSceneParams::defaultNoise() {
  sensor::DepthNoiseParams n;
  n.materials = {makeMaterial("bin", 1.118, 0.0, 0.0, 10.0), makeMaterial("matte", 1.118, 0.0, 0.0, 10.0),
                 makeMaterial("glossy", 1.586, 0.02, 0.2, 10.0), makeMaterial("chrome", 5.916, 0.05, 0.5, 10.0)};
  return n;
}

Intrinsics BinSceneParams::intrinsics() const {
  Intrinsics k;
  const double s = full_resolution ? 1.0 : 0.5;
  k.width = full_resolution ? 1280 : 640;
  k.height = full_resolution ? 1024 : 512;
  k.fx = k.fy = focal_full_px * s;
  // Centred principal point (ROBI's Ensenso file has cx = 379 px, an off-centre crop; a
  // centred one keeps the bin in the middle of every view).
  k.cx = (k.width - 1) / 2.0;
  k.cy = (k.height - 1) / 2.0;
  k.depth_unit_m = depth_unit_m;
  return k;
}

void BinSceneParams::validate(const std::string& source) const {
  auto positive = [&](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) throwDataError(source, field, "must be a positive finite number");
  };
  positive("bin.outer_x_m", bin_outer_m.x());
  positive("bin.outer_y_m", bin_outer_m.y());
  positive("bin.outer_z_m", bin_outer_m.z());
  positive("bin.wall_m", bin_wall_m);
  if (2 * bin_wall_m >= std::min(bin_outer_m.x(), bin_outer_m.y()) || bin_wall_m >= bin_outer_m.z())
    throwDataError(source, "bin.wall_m", "walls leave no inside");
  if (parts_full < 0 || parts_low < 0) throwDataError(source, "parts.count_full", "must be >= 0");
  positive("parts.min_size_m", part_min_size_m);
  if (!(part_max_size_m >= part_min_size_m)) throwDataError(source, "parts.max_size_m", "must be >= min_size_m");
  if (part_max_size_m > std::min(bin_outer_m.x(), bin_outer_m.y()) - 2 * bin_wall_m)
    throwDataError(source, "parts.max_size_m", "parts larger than the inside of the bin");
  positive("settling.time_s", settle_time_s);
  positive("settling.time_step_s", time_step_s);
  if (!(friction >= 0) || !(restitution >= 0 && restitution <= 1))
    throwDataError(source, "settling.friction", "friction >= 0, restitution in [0, 1]");
  if (views_full < 1 || views_low < 1 || views < 0) throwDataError(source, "cameras.views_full", "must be >= 1");
  if (!(elevation_min_deg >= 0 && elevation_min_deg <= elevation_max_deg && elevation_max_deg <= 90))
    throwDataError(source, "cameras.elevation_min_deg", "need 0 <= min <= max <= 90");
  positive("cameras.distance_min_m", distance_min_m);
  if (!(distance_max_m >= distance_min_m))
    throwDataError(source, "cameras.distance_max_m", "must be >= distance_min_m");
  if (!std::isfinite(look_at_height_m)) throwDataError(source, "cameras.look_at_height_m", "must be finite");
  positive("camera.focal_full_px", focal_full_px);
  positive("camera.depth_unit_m", depth_unit_m);
  positive("camera.max_render_depth_m", max_render_depth_m);
  if (!(pose_error_mm >= 0 && pose_error_mm <= 1000)) throwDataError(source, "pose_error_mm", "must lie in [0, 1000]");
  if (!(pose_error_deg >= 0 && pose_error_deg <= 180)) throwDataError(source, "pose_error_deg", "must lie in [0, 180]");
  noise.validate(source + ": noise");
  if (noise.materials.size() < 4)
    throwDataError(source, "noise.materials", "needs 4 entries: bin, matte, glossy, chrome");
}

nlohmann::json toJson(const BinSceneParams& p) {
  nlohmann::json j = {
      {"fill", toString(p.fill)},
      {"material", toString(p.material)},
      {"seed", p.seed},
      {"views", p.viewCount()},

      {"sensor", p.sensor},
      {"resolution", p.full_resolution ? "full" : "half"},
      {"settle", toString(p.settle)},
      {"bin", {{"outer_m", {p.bin_outer_m.x(), p.bin_outer_m.y(), p.bin_outer_m.z()}}, {"wall_m", p.bin_wall_m}}},
      {"parts", {{"count", p.partCount()}, {"min_size_m", p.part_min_size_m}, {"max_size_m", p.part_max_size_m}}},
      {"settling",
       {{"time_s", p.settle_time_s},
        {"time_step_s", p.time_step_s},
        {"friction", p.friction},
        {"restitution", p.restitution}}},
      {"cameras",
       {{"elevation_min_deg", p.elevation_min_deg},
        {"elevation_max_deg", p.elevation_max_deg},
        {"distance_min_m", p.distance_min_m},
        {"distance_max_m", p.distance_max_m},
        {"look_at_height_m", p.look_at_height_m}}},
      {"camera", toJson(p.intrinsics())},
      {"noise", sensor::toJson(p.noise)}};
  // Only when set, so that the parameters of existing scenes keep their bytes.
  if (p.pose_error_mm > 0 || p.pose_error_deg > 0)
    j["pose_error"] = {{"translation_mm", p.pose_error_mm},
                       {"rotation_deg", p.pose_error_deg},
                       {"profile", "smoothstep from 0 at the first view; seeded directions (pose_drift.hpp)"},
                       {"applies_to", "the noisy recording's reported poses; ground truth exact"}};
  // Only for the hand-held path: the sphere scenes' synth.json stays byte-identical.
  if (p.handheld)
    j["camera_path"] = {{"kind", "handheld"},
                        {"speed_mps", p.path_speed_mps},
                        {"rate_hz", p.path_rate_hz},
                        {"distance_m", p.path_distance_m}};
  return j;
}

namespace {

using detail::YamlReader;

}  // namespace

BinSceneParams loadBinSceneParams(const std::string& path, const BinSceneParams& defaults) {
  YAML::Node root;
  root = loadYamlFile(path);
  const YamlReader r(path);
  r.allow(root, "", {"bin", "parts", "settling", "cameras", "camera", "noise"});
  BinSceneParams p = defaults;
  if (const YAML::Node s = root["bin"]) {
    r.allow(s, "bin", {"outer_x_m", "outer_y_m", "outer_z_m", "wall_m"});
    p.bin_outer_m.x() = r.number(s, "bin", "outer_x_m", p.bin_outer_m.x());
    p.bin_outer_m.y() = r.number(s, "bin", "outer_y_m", p.bin_outer_m.y());
    p.bin_outer_m.z() = r.number(s, "bin", "outer_z_m", p.bin_outer_m.z());
    p.bin_wall_m = r.number(s, "bin", "wall_m", p.bin_wall_m);
  }
  if (const YAML::Node s = root["parts"]) {
    r.allow(s, "parts", {"count_full", "count_low", "min_size_m", "max_size_m"});
    p.parts_full = r.integer(s, "parts", "count_full", p.parts_full);
    p.parts_low = r.integer(s, "parts", "count_low", p.parts_low);
    p.part_min_size_m = r.number(s, "parts", "min_size_m", p.part_min_size_m);
    p.part_max_size_m = r.number(s, "parts", "max_size_m", p.part_max_size_m);
  }
  if (const YAML::Node s = root["settling"]) {
    r.allow(s, "settling", {"time_s", "time_step_s", "friction", "restitution"});
    p.settle_time_s = r.number(s, "settling", "time_s", p.settle_time_s);
    p.time_step_s = r.number(s, "settling", "time_step_s", p.time_step_s);
    p.friction = r.number(s, "settling", "friction", p.friction);
    p.restitution = r.number(s, "settling", "restitution", p.restitution);
  }
  if (const YAML::Node s = root["cameras"]) {
    r.allow(s, "cameras",
            {"views_full", "views_low", "elevation_min_deg", "elevation_max_deg", "distance_min_m", "distance_max_m",
             "look_at_height_m"});
    p.views_full = r.integer(s, "cameras", "views_full", p.views_full);
    p.views_low = r.integer(s, "cameras", "views_low", p.views_low);
    p.elevation_min_deg = r.number(s, "cameras", "elevation_min_deg", p.elevation_min_deg);
    p.elevation_max_deg = r.number(s, "cameras", "elevation_max_deg", p.elevation_max_deg);
    p.distance_min_m = r.number(s, "cameras", "distance_min_m", p.distance_min_m);
    p.distance_max_m = r.number(s, "cameras", "distance_max_m", p.distance_max_m);
    p.look_at_height_m = r.number(s, "cameras", "look_at_height_m", p.look_at_height_m);
  }
  if (const YAML::Node s = root["camera"]) {
    r.allow(s, "camera", {"focal_full_px", "depth_unit_m", "max_render_depth_m"});
    p.focal_full_px = r.number(s, "camera", "focal_full_px", p.focal_full_px);
    p.depth_unit_m = r.number(s, "camera", "depth_unit_m", p.depth_unit_m);
    p.max_render_depth_m = r.number(s, "camera", "max_render_depth_m", p.max_render_depth_m);
  }
  if (root["noise"]) p.noise = sensor::loadDepthNoiseParams(path, "noise", p.noise);
  p.validate(path);
  return p;
}

BinSceneParams binParamsFromSpec(const io::DatasetSpec& spec) {
  spec.allowOnly({"fill", "material", "seed", "gt", "views", "sensor", "resolution", "settle", "config",
                  "pose_error_mm", "pose_error_deg", "path", "speed_mps", "poses"});
  const std::string where = "dataset spec '" + spec.text + "'";
  BinSceneParams p;
  if (spec.has("config")) p = loadBinSceneParams(spec.get("config"));

  const std::string fill = spec.get("fill", "full");
  if (fill == "full")
    p.fill = Fill::Full;
  else if (fill == "low")
    p.fill = Fill::Low;
  else
    throw UsageError(where + ": fill: '" + fill + "' (expected full|low)");

  const std::string material = spec.get("material", "matte");
  if (material == "matte")
    p.material = MaterialClass::Matte;
  else if (material == "glossy")
    p.material = MaterialClass::Glossy;
  else if (material == "chrome")
    p.material = MaterialClass::Chrome;
  else
    throw UsageError(where + ": material: '" + material + "' (expected matte|glossy|chrome)");

  const int seed = spec.getInt("seed", 1);
  if (seed < 0) throw UsageError(where + ": seed: must be >= 0");
  p.seed = static_cast<std::uint64_t>(seed);

  p.views = spec.getInt("views", 0);
  if (p.views < 0 || p.views > 1000) throw UsageError(where + ": views: must lie in [1, 1000] (0 = default)");

  p.sensor = spec.get("sensor", "ensenso");
  if (p.sensor == "realsense") p.sensor = "d435";
  (void)sensor::makeNoiseModel(p.sensor);  // UsageError for an unknown name

  const std::string res = spec.get("resolution", "half");
  if (res == "half")
    p.full_resolution = false;
  else if (res == "full")
    p.full_resolution = true;
  else
    throw UsageError(where + ": resolution: '" + res + "' (expected half|full)");

  const std::string settle = spec.get("settle", "bullet");
  if (settle == "bullet")
    p.settle = SettleMethod::Bullet;
  else if (settle == "reject")
    p.settle = SettleMethod::Reject;
  else
    throw UsageError(where + ": settle: '" + settle + "' (expected bullet|reject)");

  const double err_mm = spec.getDouble("pose_error_mm", 0.0);
  if (!(err_mm >= 0) || !(err_mm <= 1000))
    throw UsageError(where + ": pose_error_mm: must lie in [0, 1000] (millimetres)");
  const double err_deg = spec.getDouble("pose_error_deg", 0.0);
  if (!(err_deg >= 0) || !(err_deg <= 180))
    throw UsageError(where + ": pose_error_deg: must lie in [0, 180] (degrees)");
  p.pose_error_mm = err_mm;
  p.pose_error_deg = err_deg;

  const std::string path = spec.get("path", "sphere");
  if (path != "sphere" && path != "handheld")
    throw UsageError(where + ": path: '" + path + "' (expected sphere|handheld)");
  p.handheld = path == "handheld";
  p.path_speed_mps = spec.getDouble("speed_mps", p.path_speed_mps);
  if (!(p.path_speed_mps > 0 && p.path_speed_mps <= 3))
    throw UsageError(where + ": speed_mps: must lie in (0, 3] (metres per second)");
  if (spec.has("speed_mps") && !p.handheld) throw UsageError(where + ": speed_mps: only with path=handheld");

  (void)spec.getBool("gt", false);  // validated here, used by the opener
  // poses=none: the opener hides the camera poses (a recording without them, for --track).
  const std::string poses = spec.get("poses", "given");
  if (poses != "given" && poses != "none") throw UsageError(where + ": poses: '" + poses + "' (expected given|none)");
  p.validate(spec.has("config") ? spec.get("config") : where);
  return p;
}

std::string canonicalBinSpec(const BinSceneParams& p, const std::string& config_file) {
  std::ostringstream s;
  s << "synth:bin?";
  if (!config_file.empty()) s << "config=" << config_file << "&";
  s << "fill=" << toString(p.fill) << "&material=" << toString(p.material);
  // Shortest round-trip decimals of the spec's own units; absent when zero (old names kept).
  if (p.pose_error_deg > 0) s << "&pose_error_deg=" << fmt::format("{}", p.pose_error_deg);
  if (p.pose_error_mm > 0) s << "&pose_error_mm=" << fmt::format("{}", p.pose_error_mm);
  // The hand-held path's keys appear only when set (old names kept).
  if (p.handheld) s << "&path=handheld";
  s << "&resolution=" << (p.full_resolution ? "full" : "half") << "&seed=" << p.seed << "&sensor=" << p.sensor
    << "&settle=" << toString(p.settle);
  if (p.handheld) s << "&speed_mps=" << fmt::format("{}", p.path_speed_mps);
  s << "&views=" << p.viewCount();
  return s.str();
}

}  // namespace probgrasp::synth
