// TabletopParams: defaults, validation, JSON, YAML (configs/synth/tabletop.yaml) and the
// spec parameters of `synth:tabletop`.
#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"
#include "yaml_reader.hpp"

namespace probgrasp::synth {
namespace {

bool isProcedural(const std::string& name) {
  for (const auto& n : tabletopProceduralObjects())
    if (n == name) return true;
  return false;
}

// YCB names are folder names: letters and digits only (no path tricks in the spec).
bool plausibleYcbName(const std::string& name) {
  if (name.size() <= 3 || name.rfind("Ycb", 0) != 0) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) return false;
  return true;
}

using detail::YamlReader;

}  // namespace

std::vector<std::string> tabletopProceduralObjects() { return {"box", "cylinder", "sphere", "superquadric"}; }

// Both materials without surface noise: the D435 model (Ahn et al., note 4) alone is the
// noise of the recording; edge smearing (mixed pixels) as in synth:bin.
sensor::DepthNoiseParams TabletopParams::defaultNoise() {
  sensor::DepthNoiseParams n;
  sensor::MaterialNoise table, object;
  table.name = "table";
  object.name = "object";
  table.specular_lobe_rad = object.specular_lobe_rad = 10.0 * 3.14159265358979323846 / 180.0;  // unused (no dropouts)
  n.materials = {table, object};
  return n;
}

Intrinsics TabletopParams::intrinsics() const {
  Intrinsics k;
  if (resolution == "1280x720") {
    k.width = 1280;
    k.height = 720;
    k.fx = k.fy = 1.5 * focal_vga_px;  // RealSense 1280x720 intrinsics are the VGA ones x 1.5
  } else {
    k.width = 640;
    k.height = 480;
    k.fx = k.fy = focal_vga_px;
  }
  k.cx = (k.width - 1) / 2.0;
  k.cy = (k.height - 1) / 2.0;
  k.depth_unit_m = depth_unit_m;
  return k;
}

void TabletopParams::validate(const std::string& source) const {
  auto positive = [&](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) throwDataError(source, field, "must be a positive finite number");
  };
  positive("table.size_x_m", table_size_m.x());
  positive("table.size_y_m", table_size_m.y());
  positive("table.thickness_m", table_thickness_m);
  if (!std::isfinite(table_top_z_m)) throwDataError(source, "table.top_z_m", "must be finite");
  if (!target_xy_m.allFinite() || !table_centre_xy_m.allFinite())
    throwDataError(source, "target.x_m", "must be finite");
  if ((((target_xy_m - table_centre_xy_m).cwiseAbs() - 0.5 * table_size_m).array() > 0).any())
    throwDataError(source, "target.x_m", "the target must stand on the table");
  positive("shapes.box_size_x_m", box_size_m.x());
  positive("shapes.box_size_y_m", box_size_m.y());
  positive("shapes.box_size_z_m", box_size_m.z());
  positive("shapes.cylinder_radius_m", cylinder_radius_m);
  positive("shapes.cylinder_height_m", cylinder_height_m);
  positive("shapes.sphere_radius_m", sphere_radius_m);
  positive("shapes.superquadric_half_x_m", superquadric_half_axes_m.x());
  positive("shapes.superquadric_half_y_m", superquadric_half_axes_m.y());
  positive("shapes.superquadric_half_z_m", superquadric_half_axes_m.z());
  positive("shapes.superquadric_e1", superquadric_e1);
  positive("shapes.superquadric_e2", superquadric_e2);
  positive("distractors.scale_min", distractor_scale_min);
  if (!(distractor_scale_max >= distractor_scale_min))
    throwDataError(source, "distractors.scale_max", "must be >= scale_min");
  if (!(distractor_gap_m >= 0)) throwDataError(source, "distractors.gap_m", "must be >= 0");
  positive("distractors.ring_m", distractor_ring_m);
  if (views < 1 || views > 1000) throwDataError(source, "cameras.views", "must lie in [1, 1000]");
  if (objects < 1 || objects > 20) throwDataError(source, "objects", "must lie in [1, 20]");
  if (!(theta_min_deg >= 0 && theta_min_deg <= theta_max_deg && theta_max_deg < 90))
    throwDataError(source, "cameras.theta_min_deg",
                   "need 0 <= theta_min <= theta_max < 90 (polar angle from the vertical)");
  positive("cameras.distance_min_m", distance_min_m);
  if (!(distance_max_m >= distance_min_m))
    throwDataError(source, "cameras.distance_max_m", "must be >= distance_min_m");
  positive("cameras.frame_period_s", frame_period_s);
  if (frames_per_view < 1 || frames_per_view > 300)
    throwDataError(source, "cameras.frames_per_view", "must lie in [1, 300]");
  // The generator holds both recordings in memory (about 2.5 MB per VGA frame pair).
  if (static_cast<long>(views) * frames_per_view > 3000)
    throwDataError(source, "cameras.frames_per_view", "views x frames_per_view must not exceed 3000 frames");
  positive("cameras.sensor_rate_hz", sensor_rate_hz);
  positive("camera.focal_vga_px", focal_vga_px);
  positive("camera.depth_unit_m", depth_unit_m);
  positive("camera.max_render_depth_m", max_render_depth_m);
  positive("workspace.size_m", workspace_size_m);
  if (!(workspace_below_table_m >= 0 && workspace_below_table_m < workspace_size_m))
    throwDataError(source, "workspace.below_table_m", "must lie in [0, size_m)");
  noise.validate(source + ": noise");
  if (noise.materials.size() < 2) throwDataError(source, "noise.materials", "needs 2 entries: table, object");
}

nlohmann::json toJson(const TabletopParams& p) {
  return {{"object", p.object},
          {"views", p.views},
          {"seed", p.seed},
          {"objects", p.objects},
          {"sensor", p.sensor},
          {"resolution", p.resolution},
          {"table",
           {{"size_m", {p.table_size_m.x(), p.table_size_m.y()}},
            {"thickness_m", p.table_thickness_m},
            {"top_z_m", p.table_top_z_m},
            {"centre_xy_m", {p.table_centre_xy_m.x(), p.table_centre_xy_m.y()}}}},
          {"target_xy_m", {p.target_xy_m.x(), p.target_xy_m.y()}},
          {"shapes",
           {{"box_size_m", {p.box_size_m.x(), p.box_size_m.y(), p.box_size_m.z()}},
            {"cylinder_radius_m", p.cylinder_radius_m},
            {"cylinder_height_m", p.cylinder_height_m},
            {"sphere_radius_m", p.sphere_radius_m},
            {"superquadric_half_axes_m",
             {p.superquadric_half_axes_m.x(), p.superquadric_half_axes_m.y(), p.superquadric_half_axes_m.z()}},
            {"superquadric_e1", p.superquadric_e1},
            {"superquadric_e2", p.superquadric_e2}}},
          {"distractors",
           {{"scale_min", p.distractor_scale_min},
            {"scale_max", p.distractor_scale_max},
            {"gap_m", p.distractor_gap_m},
            {"ring_m", p.distractor_ring_m}}},
          {"cameras",
           {{"theta_min_deg", p.theta_min_deg},
            {"theta_max_deg", p.theta_max_deg},
            {"distance_min_m", p.distance_min_m},
            {"distance_max_m", p.distance_max_m},
            {"frame_period_s", p.frame_period_s},
            {"frames_per_view", p.frames_per_view},
            {"sensor_rate_hz", p.sensor_rate_hz}}},
          {"camera", toJson(p.intrinsics())},
          {"max_render_depth_m", p.max_render_depth_m},
          {"workspace", {{"size_m", p.workspace_size_m}, {"below_table_m", p.workspace_below_table_m}}},
          {"noise", sensor::toJson(p.noise)}};
}

TabletopParams loadTabletopParams(const std::string& path, const TabletopParams& defaults) {
  YAML::Node root;
  root = loadYamlFile(path);
  const YamlReader r(path);
  r.allow(root, "", {"table", "target", "shapes", "distractors", "cameras", "camera", "workspace", "noise"});
  TabletopParams p = defaults;
  if (const YAML::Node s = root["table"]) {
    r.allow(s, "table", {"size_x_m", "size_y_m", "thickness_m", "top_z_m", "centre_x_m", "centre_y_m"});
    p.table_size_m.x() = r.number(s, "table", "size_x_m", p.table_size_m.x());
    p.table_size_m.y() = r.number(s, "table", "size_y_m", p.table_size_m.y());
    p.table_thickness_m = r.number(s, "table", "thickness_m", p.table_thickness_m);
    p.table_top_z_m = r.number(s, "table", "top_z_m", p.table_top_z_m);
    p.table_centre_xy_m.x() = r.number(s, "table", "centre_x_m", p.table_centre_xy_m.x());
    p.table_centre_xy_m.y() = r.number(s, "table", "centre_y_m", p.table_centre_xy_m.y());
  }
  if (const YAML::Node s = root["target"]) {
    r.allow(s, "target", {"x_m", "y_m"});
    p.target_xy_m.x() = r.number(s, "target", "x_m", p.target_xy_m.x());
    p.target_xy_m.y() = r.number(s, "target", "y_m", p.target_xy_m.y());
  }
  if (const YAML::Node s = root["shapes"]) {
    r.allow(s, "shapes",
            {"box_size_x_m", "box_size_y_m", "box_size_z_m", "cylinder_radius_m", "cylinder_height_m",
             "sphere_radius_m", "superquadric_half_x_m", "superquadric_half_y_m", "superquadric_half_z_m",
             "superquadric_e1", "superquadric_e2"});
    p.box_size_m.x() = r.number(s, "shapes", "box_size_x_m", p.box_size_m.x());
    p.box_size_m.y() = r.number(s, "shapes", "box_size_y_m", p.box_size_m.y());
    p.box_size_m.z() = r.number(s, "shapes", "box_size_z_m", p.box_size_m.z());
    p.cylinder_radius_m = r.number(s, "shapes", "cylinder_radius_m", p.cylinder_radius_m);
    p.cylinder_height_m = r.number(s, "shapes", "cylinder_height_m", p.cylinder_height_m);
    p.sphere_radius_m = r.number(s, "shapes", "sphere_radius_m", p.sphere_radius_m);
    p.superquadric_half_axes_m.x() = r.number(s, "shapes", "superquadric_half_x_m", p.superquadric_half_axes_m.x());
    p.superquadric_half_axes_m.y() = r.number(s, "shapes", "superquadric_half_y_m", p.superquadric_half_axes_m.y());
    p.superquadric_half_axes_m.z() = r.number(s, "shapes", "superquadric_half_z_m", p.superquadric_half_axes_m.z());
    p.superquadric_e1 = r.number(s, "shapes", "superquadric_e1", p.superquadric_e1);
    p.superquadric_e2 = r.number(s, "shapes", "superquadric_e2", p.superquadric_e2);
  }
  if (const YAML::Node s = root["distractors"]) {
    r.allow(s, "distractors", {"scale_min", "scale_max", "gap_m", "ring_m"});
    p.distractor_scale_min = r.number(s, "distractors", "scale_min", p.distractor_scale_min);
    p.distractor_scale_max = r.number(s, "distractors", "scale_max", p.distractor_scale_max);
    p.distractor_gap_m = r.number(s, "distractors", "gap_m", p.distractor_gap_m);
    p.distractor_ring_m = r.number(s, "distractors", "ring_m", p.distractor_ring_m);
  }
  if (const YAML::Node s = root["cameras"]) {
    r.allow(s, "cameras",
            {"views", "theta_min_deg", "theta_max_deg", "distance_min_m", "distance_max_m", "frame_period_s",
             "frames_per_view", "sensor_rate_hz"});
    p.views = r.integer(s, "cameras", "views", p.views);
    p.theta_min_deg = r.number(s, "cameras", "theta_min_deg", p.theta_min_deg);
    p.theta_max_deg = r.number(s, "cameras", "theta_max_deg", p.theta_max_deg);
    p.distance_min_m = r.number(s, "cameras", "distance_min_m", p.distance_min_m);
    p.distance_max_m = r.number(s, "cameras", "distance_max_m", p.distance_max_m);
    p.frame_period_s = r.number(s, "cameras", "frame_period_s", p.frame_period_s);
    p.frames_per_view = r.integer(s, "cameras", "frames_per_view", p.frames_per_view);
    p.sensor_rate_hz = r.number(s, "cameras", "sensor_rate_hz", p.sensor_rate_hz);
  }
  if (const YAML::Node s = root["camera"]) {
    r.allow(s, "camera", {"focal_vga_px", "depth_unit_m", "max_render_depth_m"});
    p.focal_vga_px = r.number(s, "camera", "focal_vga_px", p.focal_vga_px);
    p.depth_unit_m = r.number(s, "camera", "depth_unit_m", p.depth_unit_m);
    p.max_render_depth_m = r.number(s, "camera", "max_render_depth_m", p.max_render_depth_m);
  }
  if (const YAML::Node s = root["workspace"]) {
    r.allow(s, "workspace", {"size_m", "below_table_m"});
    p.workspace_size_m = r.number(s, "workspace", "size_m", p.workspace_size_m);
    p.workspace_below_table_m = r.number(s, "workspace", "below_table_m", p.workspace_below_table_m);
  }
  if (root["noise"]) p.noise = sensor::loadDepthNoiseParams(path, "noise", p.noise);
  p.validate(path);
  return p;
}

TabletopParams tabletopParamsFromSpec(const io::DatasetSpec& spec) {
  spec.allowOnly(
      {"object", "views", "frames_per_view", "seed", "objects", "sensor", "resolution", "ycb_root", "config", "gt"});
  const std::string where = "dataset spec '" + spec.text + "'";
  TabletopParams p;
  if (spec.has("config")) p = loadTabletopParams(spec.get("config"));

  p.object = spec.get("object", p.object);
  if (!isProcedural(p.object) && !plausibleYcbName(p.object)) {
    std::string known;
    for (const auto& n : tabletopProceduralObjects()) known += n + "|";
    throw UsageError(where + ": object: '" + p.object + "' (expected " + known +
                     "a YCB folder name such as YcbMustardBottle)");
  }
  const int seed = spec.getInt("seed", 1);
  if (seed < 0) throw UsageError(where + ": seed: must be >= 0");
  p.seed = static_cast<std::uint64_t>(seed);
  p.views = spec.getInt("views", p.views);
  if (p.views < 1 || p.views > 1000) throw UsageError(where + ": views: must lie in [1, 1000]");
  p.frames_per_view = spec.getInt("frames_per_view", p.frames_per_view);
  if (p.frames_per_view < 1 || p.frames_per_view > 300)
    throw UsageError(where + ": frames_per_view: must lie in [1, 300]");
  if (static_cast<long>(p.views) * p.frames_per_view > 3000)
    throw UsageError(where + ": frames_per_view: views x frames_per_view must not exceed 3000 frames");
  p.objects = spec.getInt("objects", p.objects);
  if (p.objects < 1 || p.objects > 20)
    throw UsageError(where + ": objects: must lie in [1, 20] (target + distractors)");
  p.sensor = spec.get("sensor", p.sensor);
  if (p.sensor == "realsense") p.sensor = "d435";
  (void)sensor::makeNoiseModel(p.sensor);  // UsageError for an unknown name
  p.resolution = spec.get("resolution", p.resolution);
  if (p.resolution != "640x480" && p.resolution != "1280x720")
    throw UsageError(where + ": resolution: '" + p.resolution + "' (expected 640x480|1280x720)");
  p.ycb_root = spec.get("ycb_root", "");
  (void)spec.getBool("gt", false);  // validated here, used by the opener
  p.validate(spec.has("config") ? spec.get("config") : where);
  return p;
}

std::string canonicalTabletopSpec(const TabletopParams& p, const std::string& config_file) {
  std::ostringstream s;
  s << "synth:tabletop?";
  if (!config_file.empty()) s << "config=" << config_file << "&";
  // Only when not 1: the one-frame-per-view recordings keep their names (and caches).
  if (p.frames_per_view != 1) s << "frames_per_view=" << p.frames_per_view << "&";
  s << "object=" << p.object << "&objects=" << p.objects << "&resolution=" << p.resolution << "&seed=" << p.seed
    << "&sensor=" << p.sensor << "&views=" << p.views;
  return s.str();
}

double TabletopParams::dwellTime() const {
  return std::max(frame_period_s, static_cast<double>(frames_per_view) / sensor_rate_hz);
}

}  // namespace probgrasp::synth
