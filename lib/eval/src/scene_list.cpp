// Scene list files (eval/robi.yaml, configs/eval/synth_bin.yaml): which scenes to
// evaluate, their categories and the fusion settings (Table 3 for ROBI).
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/eval/pipeline.hpp"

namespace fs = std::filesystem;

namespace probgrasp::eval {
namespace {
// Scalars become numbers when they parse as numbers, booleans for true/false.
nlohmann::json toJson(const YAML::Node& n, const std::string& src, const std::string& key) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (size_t i = 0; i < n.size(); ++i) a.push_back(toJson(n[i], src, key + "[" + std::to_string(i) + "]"));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : n) {
        const std::string k = kv.first.as<std::string>();
        o[k] = toJson(kv.second, src, key.empty() ? k : key + "." + k);
      }
      return o;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted
      if (s == "true") return true;
      if (s == "false") return false;
      try {
        size_t used = 0;
        const double v = std::stod(s, &used);
        if (used == s.size()) return v;
      } catch (const std::exception&) {
      }
      return s;
    }
  }
  throwDataError(src, key, "unsupported YAML node");
}

std::string str(const YAML::Node& n, const std::string& src, const std::string& key) {
  if (!n || !n.IsScalar()) throwDataError(src, key, "expected a string");
  return n.Scalar();
}
}  // namespace

SceneList loadSceneList(const std::string& path, const std::string& root_override) {
  YAML::Node doc;
  if (!fs::exists(path)) throwDataError(path, "", "scene list not found");
  doc = loadYamlFile(path);
  if (!doc.IsMap()) throwDataError(path, "", "expected a map");
  for (const auto& kv : doc) {
    const std::string k = kv.first.as<std::string>();
    if (k != "root" && k != "sensor" && k != "fusion" && k != "metrics" && k != "categories" && k != "scenes" &&
        k != "description" && k != "noisy_views")
      throwDataError(path, k, "unknown key (expected root, sensor, fusion, metrics, categories, scenes, description)");
  }
  SceneList out;
  if (doc["fusion"]) {
    if (!doc["fusion"].IsMap()) throwDataError(path, "fusion", "expected a map of fusion parameters");
    out.fusion = toJson(doc["fusion"], path, "fusion");
  }
  if (const auto m = doc["metrics"]) {
    if (!m.IsMap()) throwDataError(path, "metrics", "expected a map");
    for (const auto& kv : m) {
      const std::string k = kv.first.as<std::string>();
      const nlohmann::json v = toJson(kv.second, path, "metrics." + k);
      if (!v.is_number() || !(v.get<double>() > 0)) throwDataError(path, "metrics." + k, "expected a number > 0");
      if (k == "inlier_threshold_m")
        out.inlier_threshold_m = v.get<double>();
      else if (k == "object_distance_m")
        out.object_distance_m = v.get<double>();
      else
        throwDataError(path, "metrics." + k, "unknown key (expected inlier_threshold_m, object_distance_m)");
    }
  }
  const auto scenes = doc["scenes"];
  if (!scenes) return out;
  if (!scenes.IsSequence()) throwDataError(path, "scenes", "expected a list");
  fs::path root =
      root_override.empty() ? fs::path(doc["root"] ? str(doc["root"], path, "root") : "") : fs::path(root_override);
  if (!root.empty() && root.is_relative() && root_override.empty()) root = fs::path(path).parent_path() / root;
  const std::string sensor = doc["sensor"] ? str(doc["sensor"], path, "sensor") : "Ensenso";
  const std::string views = doc["noisy_views"] ? str(doc["noisy_views"], path, "noisy_views") : "all";
  if (views != "all" && views != "gt_subset") throwDataError(path, "noisy_views", "expected all or gt_subset");
  const auto cats = doc["categories"];
  if (cats && !cats.IsMap()) throwDataError(path, "categories", "expected a map object -> category");
  for (size_t i = 0; i < scenes.size(); ++i) {
    const YAML::Node s = scenes[i];
    const std::string key = "scenes[" + std::to_string(i) + "]";
    if (!s.IsMap()) throwDataError(path, key, "expected a map");
    EvalScene e;
    std::string object;
    if (s["spec"]) {
      e.spec = str(s["spec"], path, key + ".spec");
      if (s["gt_spec"]) e.gt_spec = str(s["gt_spec"], path, key + ".gt_spec");
    } else {
      if (root.empty()) throwDataError(path, "root", "needed for scenes given by object and scene number");
      object = str(s["object"], path, key + ".object");
      int number = 0;
      try {
        number = s["scene"].as<int>();
      } catch (const YAML::Exception&) {
        throwDataError(path, key + ".scene", "expected a scene number");
      }
      const std::string dir = (root / object / ("Scene_" + std::to_string(number))).string();
      e.spec = "robi:" + dir + (views == "gt_subset" ? "?gt_subset=1&sensor=" : "?sensor=") + sensor;
      e.gt_spec = "robi:" + dir + "?gt=1&sensor=" + sensor;
      e.name = object + "/Scene_" + std::to_string(number);
    }
    if (s["name"]) e.name = str(s["name"], path, key + ".name");
    if (s["bin"]) {
      e.bin = str(s["bin"], path, key + ".bin");
      if (e.bin != "full" && e.bin != "low") throwDataError(path, key + ".bin", "expected full or low");
    }
    if (s["category"]) {
      e.category = str(s["category"], path, key + ".category");
    } else if (!object.empty() && cats && cats[object]) {
      e.category = str(cats[object], path, "categories." + object);
    }
    e.fusion = out.fusion;
    if (s["fusion"]) {
      if (!s["fusion"].IsMap()) throwDataError(path, key + ".fusion", "expected a map");
      const nlohmann::json extra = toJson(s["fusion"], path, key + ".fusion");
      for (const auto& [k, v] : extra.items()) e.fusion[k] = v;
    }
    out.scenes.push_back(e);
  }
  return out;
}

}  // namespace probgrasp::eval
