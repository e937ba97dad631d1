// ROBI reader (Yang et al. 2021) in the dataset's real layout; see robi.hpp and
// datasets/README.md. Everything small (poses, camera, meshes) is read and validated when
// the sequence is opened; depth pixels are read lazily by frame(i).
#include <algorithm>
#include <cmath>
#include <regex>
#include <set>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "file_util.hpp"
#include "list_sequence.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/io/depth_png.hpp"
#include "probgrasp/io/robi.hpp"
#include "robi_common.hpp"

namespace fs = std::filesystem;

namespace probgrasp::io {

int robiGtViewToSensorView(int scene_number, int gt_view) {
  if (gt_view < 0) return -1;
  switch (scene_number) {
    case 1:
    case 2:
    case 3:  // GT view_0..16 -> Ensenso DEPTH_view_71..87
      return gt_view <= 16 ? 71 + gt_view : -1;
    case 6:
    case 7:  // 0-2 -> 12-14, 3 -> 16, 4 -> 18, 5 -> 22, 6..23 -> 24..41
      if (gt_view <= 2) return 12 + gt_view;
      if (gt_view == 3) return 16;
      if (gt_view == 4) return 18;
      if (gt_view == 5) return 22;
      return gt_view <= 23 ? 24 + (gt_view - 6) : -1;
    case 4:
    case 5:  // same index, views 0..105
      return gt_view <= 105 ? gt_view : -1;
    case 8:
    case 9:  // same index, views 0..67
      return gt_view <= 67 ? gt_view : -1;
    default:
      return -1;
  }
}

namespace {

// Pose units (robi.hpp, datasets/README.md). ROBI stores camera and object poses in
// millimetres. With pose_unit=auto (the default) the unit is decided once per scene from
// the largest |translation component| over all camera and object poses: above
// kMillimetreThreshold the file is in millimetres, otherwise in metres. A bin-picking or
// tabletop camera stays within a few metres of the world origin, so metre-valued
// translations never exceed 10, while ROBI's millimetre translations are in the hundreds.
// pose_unit=mm or pose_unit=m overrides the decision.
constexpr double kMillimetreThreshold = 10.0;

struct ViewRef {
  int view = 0;
  fs::path png;
  fs::path json;  ///< cam_pose source
};

struct RawPose {
  Transform T;  ///< translation still in file units
  std::string source;
};

int parseViewName(const std::string& line, const std::string& source, size_t line_no) {
  static const std::regex re("^(?:DEPTH_)?view_([0-9]{1,9})$");
  std::smatch m;
  if (!std::regex_match(line, m, re))
    throwDataError(source, "line " + std::to_string(line_no),
                   "expected a view name like 'view_12', got '" + line + "'");
  return std::stoi(m[1].str());
}

RawPose readCamPose(const fs::path& json_path, const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("cam_pose")) throwDataError(json_path.string(), "cam_pose", "missing");
  return {transformFromJson(j.at("cam_pose"), json_path.string(), "cam_pose"), json_path.string()};
}

fs::path findCameraFile(const fs::path& scene_dir, const std::string& sensor) {
  const std::string name = sensor + "_DEPTH.yml";
  std::vector<fs::path> looked;
  std::error_code ec;
  fs::path dir = fs::absolute(scene_dir, ec).lexically_normal();
  // Scene_N, OBJECT, ROOT, then ROOT's parents up to the filesystem root: cam/<Sensor>_DEPTH.yml.
  while (true) {
    const fs::path candidate = dir / "cam" / name;
    looked.push_back(candidate);
    if (fs::is_regular_file(candidate, ec)) return candidate;
    if (!dir.has_parent_path() || dir.parent_path() == dir) break;
    dir = dir.parent_path();
  }
  std::string list;
  for (const auto& p : looked) list += "\n  " + p.string();
  throwDataError(scene_dir.string(), "cam",
                 "no camera file " + name + " found (give ?cam=FILE.yml); looked in:" + list);
}

// Reads a ROBI scene's metadata (intrinsics, poses, objects); the frames themselves are
// loaded lazily by the same PNG-list sequence the `dir:` flavours use.
class RobiSceneReader {
 public:
  explicit RobiSceneReader(const DatasetSpec& spec);
  std::unique_ptr<Sequence> release() {
    return std::make_unique<detail::PngListSequence>(std::move(meta_), k_, std::move(frames_), std::move(scene_));
  }

 private:
  using FrameRef = detail::PngFrameRef;
  SequenceMetadata meta_;
  Intrinsics k_;
  Scene scene_;
  std::vector<FrameRef> frames_;
};

RobiSceneReader::RobiSceneReader(const DatasetSpec& spec) {
  spec.allowOnly({"sensor", "gt", "gt_subset", "pose_unit", "cam", "models", "model_unit", "category"});
  const fs::path scene_dir = fs::path(spec.path).lexically_normal();
  std::error_code ec;
  if (!fs::is_directory(scene_dir, ec))
    throwDataError(spec.path, "", "scene folder not found (expected robi:ROOT/OBJECT/Scene_N)");
  const fs::path scene_abs = fs::absolute(scene_dir, ec).lexically_normal();
  const std::string scene_name = (scene_abs.has_filename() ? scene_abs : scene_abs.parent_path()).filename().string();
  const fs::path object_dir =
      scene_abs.has_filename() ? scene_abs.parent_path() : scene_abs.parent_path().parent_path();
  const std::string object_name = object_dir.filename().string();
  const fs::path root = object_dir.parent_path();
  int scene_number = -1;
  {
    std::smatch m;
    static const std::regex re("^Scene_([0-9]{1,6})$");
    if (std::regex_match(scene_name, m, re)) scene_number = std::stoi(m[1].str());
  }

  const std::string sensor = spec.get("sensor", "Ensenso");
  if (sensor.empty() || sensor.find('/') != std::string::npos)
    throw UsageError("dataset spec '" + spec.text + "': sensor: '" + sensor +
                     "' is not a sensor folder name (Ensenso|RealSense)");
  const bool gt = spec.getBool("gt", false);
  const bool gt_subset = spec.getBool("gt_subset", false);
  const std::string pose_unit = spec.get("pose_unit", "auto");
  if (pose_unit != "auto" && pose_unit != "mm" && pose_unit != "m")
    throw UsageError("dataset spec '" + spec.text + "': pose_unit: '" + pose_unit + "' (expected auto|mm|m)");
  const std::string model_unit = spec.get("model_unit", "mm");
  if (model_unit != "mm" && model_unit != "m")
    throw UsageError("dataset spec '" + spec.text + "': model_unit: '" + model_unit + "' (expected mm|m)");

  // probgrasp extension written by writeRobiScene (absent in the real dataset).
  nlohmann::json info = nlohmann::json::object();
  const fs::path info_path = scene_dir / "scene_info.json";
  if (fs::exists(info_path, ec)) {
    info = detail::readJsonFile(info_path);
    if (!info.is_object()) throwDataError(info_path.string(), "", "expected a JSON object");
  }
  const bool identity_gt_mapping = info.value("gt_view_mapping", std::string()) == "identity";
  if ((gt || gt_subset) && sensor != "Ensenso" && !identity_gt_mapping)
    throw UsageError("dataset spec '" + spec.text + "': gt: ROBI's ground-truth depth exists only for sensor=Ensenso");

  // Camera.
  const fs::path cam_path = spec.has("cam") ? fs::path(spec.get("cam")) : findCameraFile(scene_dir, sensor);
  k_ = detail::readRobiCameraFile(cam_path);

  const fs::path sensor_dir = scene_dir / sensor;
  auto sensorView = [&](int view) {
    ViewRef r;
    r.view = view;
    r.png = sensor_dir / "Depth" / ("DEPTH_view_" + std::to_string(view) + ".png");
    r.json = sensor_dir / "Depth" / ("DEPTH_view_" + std::to_string(view) + ".json");
    return r;
  };

  // GT views (GT_Depth_Raw/, or GT_Depth/ as the toolkit README calls it).
  fs::path gt_dir = scene_dir / "GT_Depth_Raw";
  if (!fs::is_directory(gt_dir, ec) && fs::is_directory(scene_dir / "GT_Depth", ec)) gt_dir = scene_dir / "GT_Depth";
  auto gtToSensor = [&](int gt_view) {
    return identity_gt_mapping ? gt_view : robiGtViewToSensorView(scene_number, gt_view);
  };
  std::vector<ViewRef> views;
  if (gt || gt_subset) {
    if (!fs::is_directory(gt_dir, ec))
      throwDataError((scene_dir / "GT_Depth_Raw").string(), "",
                     "ground-truth depth folder not found (gt=1 / gt_subset=1)");
  }
  if (gt) {
    for (const auto& [number, png] : detail::numberedFiles(gt_dir, "DEPTH_view_", ".png")) {
      ViewRef r;
      r.view = static_cast<int>(number);
      r.png = png;
      fs::path json = png;
      json.replace_extension(".json");
      if (fs::is_regular_file(json, ec)) {
        r.json = json;
      } else {
        const int sv = gtToSensor(r.view);
        if (sv < 0)
          throwDataError(png.string(), "view index",
                         "GT view " + std::to_string(r.view) + " has no sensor view in scene " +
                             std::to_string(scene_number) +
                             " (ROBI toolkit mapping) and no JSON of its own for the camera pose");
        r.json = sensorView(sv).json;
      }
      views.push_back(r);
    }
    if (views.empty()) throwDataError(gt_dir.string(), "", "no DEPTH_view_K.png files");
  } else {
    if (!fs::is_directory(sensor_dir, ec)) throwDataError(sensor_dir.string(), "", "sensor folder not found");
    const fs::path list = sensor_dir / "list.txt";
    const auto lines = detail::readLines(list, false);
    std::set<int> keep;
    if (gt_subset) {
      for (const auto& [number, png] : detail::numberedFiles(gt_dir, "DEPTH_view_", ".png")) {
        const int sv = gtToSensor(static_cast<int>(number));
        if (sv >= 0) keep.insert(sv);
      }
    }
    for (size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].empty()) continue;
      const int view = parseViewName(lines[i], list.string(), i + 1);
      if (gt_subset && !keep.count(view)) continue;
      views.push_back(sensorView(view));
    }
    if (views.empty())
      throwDataError(list.string(), "", gt_subset ? "no listed view has ground-truth depth" : "lists no views");
  }

  // Poses, in file units first so the unit can be decided from all of them.
  std::vector<RawPose> cams;
  std::vector<double> stamps;
  for (size_t i = 0; i < views.size(); ++i) {
    const nlohmann::json j = detail::readJsonFile(views[i].json);
    cams.push_back(readCamPose(views[i].json, j));
    stamps.push_back(j.contains("timestamp_s") && j["timestamp_s"].is_number() ? j["timestamp_s"].get<double>()
                                                                               : static_cast<double>(i));
  }
  struct RawObject {
    std::string key;
    RawPose pose;
  };
  std::vector<RawObject> objects;
  const fs::path gt_poses = scene_dir / "GT_world2obj.json";
  if (fs::exists(gt_poses, ec)) {
    const nlohmann::json j = detail::readJsonFile(gt_poses);
    if (!j.is_object()) throwDataError(gt_poses.string(), "", "expected an object of OBJECT_KEY: 4x4 pose");
    for (const auto& [key, value] : j.items())
      objects.push_back({key, {transformFromJson(value, gt_poses.string(), key), gt_poses.string()}});
    std::sort(objects.begin(), objects.end(),
              [](const RawObject& a, const RawObject& b) { return detail::naturalLess(a.key, b.key); });
  } else {
    spdlog::warn("{}: not found: the scene has no ground-truth object poses", gt_poses.string());
  }
  double max_t = 0;
  for (const auto& c : cams) max_t = std::max(max_t, c.T.translation().cwiseAbs().maxCoeff());
  for (const auto& o : objects) max_t = std::max(max_t, o.pose.T.translation().cwiseAbs().maxCoeff());
  const bool millimetres = pose_unit == "mm" || (pose_unit == "auto" && max_t > kMillimetreThreshold);
  const double to_m = millimetres ? 1e-3 : 1.0;

  for (size_t i = 0; i < views.size(); ++i)
    frames_.push_back({views[i].png, detail::scaleTranslation(cams[i].T, to_m), stamps[i]});

  // Objects and meshes.
  const std::string category = spec.get("category", info.value("category", std::string()));
  const nlohmann::json info_objects = info.value("objects", nlohmann::json::object());
  std::vector<fs::path> model_dirs;
  if (spec.has("models")) {
    model_dirs.push_back(spec.get("models"));
    if (!fs::is_directory(model_dirs[0], ec))
      throwDataError(model_dirs[0].string(), "models", "models folder not found");
  } else {
    model_dirs = {root / "models", root / "Models", root / "CAD_models", object_dir / "models"};
  }
  const double model_scale = model_unit == "mm" ? 1e-3 : 1.0;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes;
  std::map<std::string, std::string> mesh_paths;
  std::set<std::string> missing_models;
  auto meshFor = [&](const std::string& model) -> std::shared_ptr<const TriangleMesh> {
    if (meshes.count(model)) return meshes[model];
    for (const auto& dir : model_dirs) {
      for (const char* ext : detail::kRobiModelExtensions) {
        const fs::path p = dir / (model + ext);
        if (fs::is_regular_file(p, ec)) {
          auto mesh = std::make_shared<TriangleMesh>(geometry::loadMesh(p.string(), model_scale));
          mesh->validate(p.string());
          mesh_paths[model] = p.string();
          return meshes[model] = mesh;
        }
      }
    }
    if (spec.has("models"))
      throwDataError(model_dirs[0].string(), "models", "no mesh " + model + ".{ply,stl,obj} in the models folder");
    missing_models.insert(model);
    return meshes[model] = nullptr;
  };
  auto objectFromInfo = [&](const std::string& key, const nlohmann::json& entry, const Transform& T_W_O,
                            int fallback_id) {
    ObjectInstance o;
    o.name = key;
    o.T_W_O = T_W_O;
    o.category = entry.value("category", category);
    o.id = entry.value("id", fallback_id);
    const std::string model = entry.value("model", fallback_id < 0 ? key : object_name);
    if (model.empty()) return o;  // written without a mesh
    o.mesh = meshFor(model);
    if (o.mesh) o.mesh_path = mesh_paths[model];
    return o;
  };
  for (size_t i = 0; i < objects.size(); ++i) {
    int id = static_cast<int>(i) + 1;
    std::smatch m;
    static const std::regex re("^Object_([0-9]{1,6})$");
    if (std::regex_match(objects[i].key, m, re)) id = std::stoi(m[1].str());
    const nlohmann::json entry = info_objects.value(objects[i].key, nlohmann::json::object());
    scene_.objects.push_back(
        objectFromInfo(objects[i].key, entry, detail::scaleTranslation(objects[i].pose.T, to_m), id));
  }
  // Fixtures (bin, table) only exist in probgrasp-written scenes: scene_info.json "fixtures".
  if (info.contains("fixtures")) {
    int id = -1;
    for (const auto& [key, entry] : info["fixtures"].items()) {
      if (!entry.contains("T_W_O")) throwDataError(info_path.string(), "fixtures." + key + ".T_W_O", "missing");
      const Transform T = transformFromJson(entry["T_W_O"], info_path.string(), "fixtures." + key + ".T_W_O");
      scene_.fixtures.push_back(objectFromInfo(key, entry, detail::scaleTranslation(T, to_m), id));
      scene_.fixtures.back().id = -1;
    }
  }

  scene_.name = object_name + "/" + scene_name;
  meta_.spec = spec.text;
  meta_.kind = "robi";
  meta_.name = scene_.name + (gt ? " (ground truth)" : "");
  meta_.sensor = detail::robiNoiseModel(sensor);
  if (meta_.sensor.empty()) meta_.sensor = info.value("noise_model", std::string());
  meta_.category = category;
  meta_.extra["sensor_folder"] = sensor;
  meta_.extra["scene_number"] = std::to_string(scene_number);
  meta_.extra["recording"] = gt ? "ground truth (" + gt_dir.filename().string() + ")" : "sensor";
  meta_.extra["camera_file"] = cam_path.string();
  meta_.extra["pose_unit"] = std::string(millimetres ? "mm" : "m") + (pose_unit == "auto" ? " (auto)" : " (given)");
  // The model files' unit (ROBI's CAD models and the ones probgrasp writes are in mm);
  // the scene's object meshes and bboxes are in metres after scaling.
  meta_.extra["model_unit"] = model_unit;
  if (!missing_models.empty()) {
    std::string looked;
    for (const auto& d : model_dirs) looked += (looked.empty() ? "" : ", ") + d.string();
    std::string names;
    for (const auto& n : missing_models) names += (names.empty() ? "" : ", ") + n;
    meta_.extra["models"] = "not found: " + names + " (looked in " + looked + ")";
    spdlog::info("ROBI {}: no mesh for {} (looked in {}); objects have poses but no meshes", scene_.name, names,
                 looked);
  }
}

}  // namespace

std::unique_ptr<Sequence> openRobi(const DatasetSpec& spec) { return RobiSceneReader(spec).release(); }

}  // namespace probgrasp::io
