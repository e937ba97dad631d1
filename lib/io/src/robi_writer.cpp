// writeRobiScene: the exact layout openRobi reads, with poses in millimetres and depth as
// round(z / depth_unit_m) counts, like the real dataset. Adds the probgrasp extension
// Scene_N/scene_info.json (category, per-object model names, fixtures, identity GT view
// mapping) that the real dataset does not have.
#include <cmath>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "file_util.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/io/depth_png.hpp"
#include "probgrasp/io/robi.hpp"
#include "robi_common.hpp"

namespace fs = std::filesystem;

namespace {
// ASCII PLY (shortest round-trip floats): assimp 5.2's binary PLY reader skips
// whitespace after end_header and so eats a first vertex byte of 0x0a (e.g. -0.01f).
constexpr bool kAsciiPly = true;
}  // namespace

namespace probgrasp::io {
namespace {

nlohmann::json poseMm(const Transform& T) { return toJson(detail::scaleTranslation(T, 1000.0)); }

void makeDirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throwDataError(p.string(), "", "cannot create folder: " + ec.message());
}

void writeJson(const fs::path& p, const nlohmann::json& j) { writeFileAtomically(p, j.dump(2) + "\n"); }

void writeFrame(const DepthFrame& f, size_t view, const fs::path& depth_dir, const Intrinsics& k) {
  if (f.depth.width() != k.width || f.depth.height() != k.height)
    throwDataError(f.source.empty() ? depth_dir.string() : f.source, "depth",
                   "frame is " + std::to_string(f.depth.width()) + "x" + std::to_string(f.depth.height()) +
                       ", intrinsics say " + std::to_string(k.width) + "x" + std::to_string(k.height));
  const std::string stem = "DEPTH_view_" + std::to_string(view);
  writeDepthPng(f.depth, (depth_dir / (stem + ".png")).string(), k.depth_unit_m);
  writeJson(depth_dir / (stem + ".json"), {{"cam_pose", poseMm(f.T_W_C)}, {"timestamp_s", f.timestamp_s}});
}

}  // namespace

void writeRobiScene(const RobiSceneData& data, const fs::path& root) {
  const std::string where = (root / data.object_name).string();
  if (data.object_name.empty() || data.object_name.find('/') != std::string::npos)
    throwDataError(where, "object_name", "must be a plain folder name");
  if (data.sensor.empty() || data.sensor.find('/') != std::string::npos)
    throwDataError(where, "sensor", "must be a plain folder name");
  if (data.scene_number < 0) throwDataError(where, "scene_number", "must be non-negative");
  data.intrinsics.validate(where + ": intrinsics");
  if (!data.gt_frames.empty() && data.gt_frames.size() != data.frames.size())
    throwDataError(where, "gt_frames",
                   "must be empty or as many as frames (" + std::to_string(data.frames.size()) + ")");

  const fs::path scene_dir = root / data.object_name / ("Scene_" + std::to_string(data.scene_number));
  const fs::path depth_dir = scene_dir / data.sensor / "Depth";
  makeDirs(depth_dir);
  makeDirs(root / "cam");
  makeDirs(root / "models");

  // Camera file shared by all scenes below ROOT: must agree with an existing one.
  const fs::path cam = root / "cam" / (data.sensor + "_DEPTH.yml");
  const std::string cam_text = detail::robiCameraYaml(data.intrinsics);
  std::error_code ec;
  if (fs::exists(cam, ec)) {
    if (!(detail::readRobiCameraFile(cam) == data.intrinsics))
      throwDataError(cam.string(), "", "exists with different intrinsics than the scene being written");
  } else {
    writeFileAtomically(cam, cam_text);
  }

  // Noisy recording: list.txt + Depth/DEPTH_view_K.{png,json}, K = position in the sequence.
  std::ostringstream list;
  Progress progress("write " + data.object_name + "/Scene_" + std::to_string(data.scene_number),
                    data.frames.size() + data.gt_frames.size());
  for (size_t i = 0; i < data.frames.size(); ++i) {
    writeFrame(data.frames[i], i, depth_dir, data.intrinsics);
    list << "view_" << i << "\n";
    progress.advance();
  }
  writeFileAtomically(scene_dir / data.sensor / "list.txt", list.str());

  // Ground truth recording, same view indices (scene_info.json says so: "identity").
  if (!data.gt_frames.empty()) {
    const fs::path gt_dir = scene_dir / "GT_Depth_Raw";
    makeDirs(gt_dir);
    for (size_t i = 0; i < data.gt_frames.size(); ++i) {
      writeFrame(data.gt_frames[i], i, gt_dir, data.intrinsics);
      progress.advance();
    }
  }

  // Objects, models (mm) and the scene info.
  nlohmann::json gt = nlohmann::json::object();
  nlohmann::json info_objects = nlohmann::json::object();
  nlohmann::json info_fixtures = nlohmann::json::object();
  std::map<const TriangleMesh*, std::string> model_of;
  std::set<std::string> names;
  auto modelName = [&](const ObjectInstance& o) -> std::string {
    if (!o.mesh) return "";
    auto it = model_of.find(o.mesh.get());
    if (it != model_of.end()) return it->second;
    std::string stem = o.name;
    for (char& c : stem)
      if (c == '/' || c == '\\' || c == ' ') c = '_';
    TriangleMesh mm = *o.mesh;
    for (auto& v : mm.vertices) v *= 1000.0f;  // models are written in millimetres, like ROBI's CAD models
    // Several scenes share ROOT/models: reuse an identical file, never replace a different
    // one (that would change another scene's objects); take NAME_2, NAME_3, ... instead.
    const fs::path tmp = root / "models" / (".incoming_" + stem + ".ply");
    geometry::writeMeshPly(mm, tmp.string(), kAsciiPly, "millimetres");
    const std::string bytes = detail::readTextFile(tmp);
    std::string model = stem;
    for (int n = 2;; ++n) {
      const fs::path target = root / "models" / (model + ".ply");
      if (!fs::exists(target, ec)) {
        fs::rename(tmp, target, ec);
        if (ec) throwDataError(target.string(), "", "cannot write model: " + ec.message());
        break;
      }
      if (detail::readTextFile(target) == bytes) {
        fs::remove(tmp, ec);
        break;
      }
      model = stem + "_" + std::to_string(n);
    }
    model_of[o.mesh.get()] = model;
    return model;
  };
  auto entryFor = [&](const ObjectInstance& o, bool fixture) {
    if (o.name.empty()) throwDataError(where, "scene.objects", "an object has no name");
    if (!names.insert(o.name).second) throwDataError(where, "scene.objects", "duplicate object name '" + o.name + "'");
    nlohmann::json e = {{"id", o.id}};
    if (!o.category.empty()) e["category"] = o.category;
    e["model"] = modelName(o);  // empty: no mesh
    if (fixture) e["T_W_O"] = poseMm(o.T_W_O);
    return e;
  };
  for (const auto& o : data.scene.objects) {
    gt[o.name] = poseMm(o.T_W_O);
    info_objects[o.name] = entryFor(o, false);
  }
  for (const auto& o : data.scene.fixtures) info_fixtures[o.name] = entryFor(o, true);
  writeJson(scene_dir / "GT_world2obj.json", gt);
  nlohmann::json info = {{"writer", "probgrasp"}, {"gt_view_mapping", "identity"}, {"pose_unit", "mm"},
                         {"model_unit", "mm"},    {"objects", info_objects},       {"fixtures", info_fixtures}};
  if (!data.category.empty()) info["category"] = data.category;
  if (!data.scene.name.empty()) info["scene_name"] = data.scene.name;
  writeJson(scene_dir / "scene_info.json", info);
}

}  // namespace probgrasp::io
