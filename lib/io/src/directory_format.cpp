// `dir:` datasets: flavour detection, probgrasp's plain format (reader and writer).
//
// Plain format (datasets/README.md): DIR/dataset.json
//   {"format": "probgrasp-dir", "version": 1, "name", "source_spec", "source_kind", "sensor", "category",
//    "intrinsics": {width, height, fx, fy, cx, cy, depth_unit_m},
//    "frames": [{"file": "depth/000000.png", "timestamp_s": 0.0, "T_W_C": 4x4 row-major, metres}],
//    "objects": [{"name", "category", "id", "T_W_O": 4x4, "mesh": "meshes/NAME.ply" (metres) or absent}],
//    "fixtures": [same as objects]}
// DIR/depth/NNNNNN.png: 16-bit counts of depth_unit_m, 0 = invalid.
#include "probgrasp/io/directory_format.hpp"

#include <cstdio>
#include <set>

#include <nlohmann/json.hpp>

#include "file_util.hpp"
#include "list_sequence.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/io/depth_png.hpp"

namespace fs = std::filesystem;

namespace {
// ASCII PLY (shortest round-trip floats): assimp 5.2's binary PLY reader skips
// whitespace after end_header and so eats a first vertex byte of 0x0a (e.g. -0.01f).
constexpr bool kAsciiPly = true;
}  // namespace

namespace probgrasp::io {
namespace detail {
namespace {

constexpr const char* kPlainFormat = "probgrasp-dir";
constexpr int kPlainVersion = 1;

const nlohmann::json& field(const nlohmann::json& j, const std::string& key, const std::string& src,
                            const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throwDataError(src, path + key, "missing");
  return j.at(key);
}

std::string stringField(const nlohmann::json& j, const std::string& key, const std::string& src,
                        const std::string& path, const std::string& fallback = "") {
  if (!j.contains(key)) return fallback;
  if (!j.at(key).is_string()) throwDataError(src, path + key, "must be a string");
  return j.at(key).get<std::string>();
}

std::vector<ObjectInstance> readObjects(const nlohmann::json& list, const fs::path& dir, const std::string& src,
                                        const std::string& what) {
  std::vector<ObjectInstance> out;
  if (!list.is_array()) throwDataError(src, what, "must be an array");
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = what + "[" + std::to_string(i) + "].";
    const auto& e = list[i];
    ObjectInstance o;
    o.name = stringField(e, "name", src, path);
    if (o.name.empty()) throwDataError(src, path + "name", "missing");
    o.category = stringField(e, "category", src, path);
    if (e.contains("id")) {
      if (!e["id"].is_number_integer()) throwDataError(src, path + "id", "must be an integer");
      o.id = e["id"].get<int>();
    }
    o.T_W_O = transformFromJson(field(e, "T_W_O", src, path), src, path + "T_W_O");
    const std::string mesh = stringField(e, "mesh", src, path);
    if (!mesh.empty()) {
      if (!meshes.count(mesh)) {
        auto m = std::make_shared<TriangleMesh>(geometry::loadMesh((dir / mesh).string(), 1.0));
        m->validate((dir / mesh).string());
        meshes[mesh] = m;
      }
      o.mesh = meshes[mesh];
      o.mesh_path = (dir / mesh).string();
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace

std::unique_ptr<Sequence> openPlainDirectory(const DatasetSpec& spec) {
  spec.allowOnly({"format"});
  const fs::path dir(spec.path);
  const fs::path json_path = dir / "dataset.json";
  const std::string src = json_path.string();
  const nlohmann::json j = readJsonFile(json_path);
  if (!j.is_object()) throwDataError(src, "", "expected a JSON object");
  if (stringField(j, "format", src, "") != kPlainFormat)
    throwDataError(src, "format", std::string("expected \"") + kPlainFormat + "\"");
  const auto& version = field(j, "version", src, "");
  if (!version.is_number_integer() || version.get<int>() != kPlainVersion)
    throwDataError(src, "version", "unsupported (this reader knows version " + std::to_string(kPlainVersion) + ")");
  Intrinsics k = intrinsicsFromJson(field(j, "intrinsics", src, ""), src + ": intrinsics");
  const auto& frames = field(j, "frames", src, "");
  if (!frames.is_array() || frames.empty()) throwDataError(src, "frames", "must be a non-empty array");
  std::vector<PngFrameRef> refs;
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string path = "frames[" + std::to_string(i) + "].";
    const auto& f = frames[i];
    PngFrameRef r;
    const std::string file = stringField(f, "file", src, path);
    if (file.empty()) throwDataError(src, path + "file", "missing");
    r.png = dir / file;
    const auto& t = field(f, "timestamp_s", src, path);
    if (!t.is_number() || !std::isfinite(t.get<double>()))
      throwDataError(src, path + "timestamp_s", "must be a finite number");
    r.timestamp_s = t.get<double>();
    r.T_W_C = transformFromJson(field(f, "T_W_C", src, path), src, path + "T_W_C");
    refs.push_back(r);
  }
  Scene scene;
  scene.name = stringField(j, "name", src, "");
  if (j.contains("objects")) scene.objects = readObjects(j["objects"], dir, src, "objects");
  if (j.contains("fixtures")) scene.fixtures = readObjects(j["fixtures"], dir, src, "fixtures");
  SequenceMetadata meta;
  meta.spec = spec.text;
  meta.kind = "dir";
  meta.name = scene.name.empty() ? dir.filename().string() : scene.name;
  meta.sensor = stringField(j, "sensor", src, "");
  meta.category = stringField(j, "category", src, "");
  meta.extra["flavour"] = "plain";
  if (j.contains("source_spec") && j["source_spec"].is_string()) meta.extra["source_spec"] = j["source_spec"];
  return std::make_unique<PngListSequence>(meta, k, std::move(refs), std::move(scene));
}

}  // namespace detail

std::unique_ptr<Sequence> openDirectory(const DatasetSpec& spec) {
  const fs::path dir(spec.path);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throwDataError(spec.path, "", "dataset folder not found");
  std::string format = spec.get("format", "auto");
  if (format == "auto") {
    if (fs::exists(dir / "dataset.json", ec)) {
      format = "plain";
    } else if (fs::exists(dir / "depth.txt", ec) || fs::exists(dir / "groundtruth.txt", ec)) {
      format = "tum";
    } else if (fs::exists(dir / "camera-intrinsics.txt", ec) ||
               !detail::numberedFiles(dir, "frame-", ".depth.png").empty()) {
      format = "3dmatch";
    } else {
      throwDataError(
          spec.path, "",
          "not a known dir: flavour: expected dataset.json (probgrasp plain format), depth.txt + "
          "groundtruth.txt (TUM RGB-D) or frame-XXXXXX.depth.png + camera-intrinsics.txt (3DMatch / 7-Scenes)");
    }
  }
  if (format == "plain") return detail::openPlainDirectory(spec);
  if (format == "tum") return detail::openTumDirectory(spec);
  if (format == "3dmatch") return detail::open3DMatchDirectory(spec);
  throw UsageError("dataset spec '" + spec.text + "': format: '" + format + "' (expected auto|plain|3dmatch|tum)");
}

void writeDirectoryDataset(const Sequence& seq, const fs::path& out, bool overwrite) {
  const Intrinsics& k = seq.intrinsics();
  k.validate(seq.metadata().spec + ": intrinsics");
  AtomicDirectory dir(out, overwrite);
  const fs::path stage = dir.staging();
  std::error_code ec;
  fs::create_directories(stage / "depth", ec);
  if (ec) throwDataError((stage / "depth").string(), "", "cannot create folder: " + ec.message());

  nlohmann::json frames = nlohmann::json::array();
  for (size_t i = 0; i < seq.size(); ++i) {
    const DepthFrame f = seq.frame(i);
    if (f.depth.width() != k.width || f.depth.height() != k.height)
      throwDataError(f.source, "depth", "frame size differs from the intrinsics");
    char name[32];
    std::snprintf(name, sizeof(name), "depth/%06zu.png", i);
    writeDepthPng(f.depth, (stage / name).string(), k.depth_unit_m);
    frames.push_back({{"file", name}, {"timestamp_s", f.timestamp_s}, {"T_W_C", toJson(f.T_W_C)}});
  }

  std::map<const TriangleMesh*, std::string> written;
  std::set<std::string> used;
  auto objects = [&](const std::vector<ObjectInstance>& list) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& o : list) {
      nlohmann::json e = {{"name", o.name}, {"id", o.id}, {"T_W_O", toJson(o.T_W_O)}};
      if (!o.category.empty()) e["category"] = o.category;
      if (o.mesh) {
        auto it = written.find(o.mesh.get());
        if (it == written.end()) {
          std::string stem = o.name.empty() ? "mesh" : o.name;
          for (char& c : stem)
            if (c == '/' || c == '\\' || c == ' ' || c == ':') c = '_';
          std::string file = "meshes/" + stem + ".ply";
          for (int n = 2; used.count(file); ++n) file = "meshes/" + stem + "_" + std::to_string(n) + ".ply";
          used.insert(file);
          fs::create_directories(stage / "meshes", ec);
          geometry::writeMeshPly(*o.mesh, (stage / file).string(), kAsciiPly);
          it = written.emplace(o.mesh.get(), file).first;
        }
        e["mesh"] = it->second;
      }
      a.push_back(e);
    }
    return a;
  };
  const auto& meta = seq.metadata();
  nlohmann::json j = {{"format", detail::kPlainFormat},
                      {"version", detail::kPlainVersion},
                      {"name", meta.name},
                      {"source_spec", meta.spec},
                      {"source_kind", meta.kind},
                      {"sensor", meta.sensor},
                      {"category", meta.category},
                      {"intrinsics", toJson(k)},
                      {"frames", frames},
                      {"objects", objects(seq.scene().objects)},
                      {"fixtures", objects(seq.scene().fixtures)}};
  writeFileAtomically(stage / "dataset.json", j.dump(2) + "\n");
  dir.commit();
}

}  // namespace probgrasp::io
