// DepthNoiseParams <-> YAML / JSON (keys carry their units).
#include <cmath>
#include <sstream>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/sensor/depth_noise.hpp"

namespace probgrasp::sensor {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

class Reader {
 public:
  Reader(std::string file, std::string prefix) : file_(std::move(file)), prefix_(std::move(prefix)) {}

  double number(const YAML::Node& node, const std::string& key, double fallback) const {
    const YAML::Node v = node[key];
    if (!v) return fallback;
    try {
      const double x = v.as<double>();
      if (!std::isfinite(x) && !(std::isinf(x) && key == "max_depth_m"))
        throwDataError(file_, field(key), "must be finite");
      return x;
    } catch (const YAML::Exception&) {
      throwDataError(file_, field(key), "must be a number");
    }
  }
  bool boolean(const YAML::Node& node, const std::string& key, bool fallback) const {
    const YAML::Node v = node[key];
    if (!v) return fallback;
    try {
      return v.as<bool>();
    } catch (const YAML::Exception&) {
      throwDataError(file_, field(key), "must be true or false");
    }
  }
  int integer(const YAML::Node& node, const std::string& key, int fallback) const {
    const YAML::Node v = node[key];
    if (!v) return fallback;
    try {
      return v.as<int>();
    } catch (const YAML::Exception&) {
      throwDataError(file_, field(key), "must be an integer");
    }
  }
  std::string field(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  Reader child(const std::string& key) const { return Reader(file_, field(key)); }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string prefix_;
};

void checkKeys(const YAML::Node& node, const Reader& r, std::initializer_list<const char*> allowed) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) throwDataError(r.file(), r.field(key), "unknown key");
  }
}

}  // namespace

DepthNoiseParams loadDepthNoiseParams(const std::string& path, const std::string& node_path,
                                      const DepthNoiseParams& defaults) {
  YAML::Node root;
  root = loadYamlFile(path);
  YAML::Node node = root;
  std::string prefix;
  if (!node_path.empty()) {
    std::stringstream ss(node_path);
    std::string part;
    while (std::getline(ss, part, '.')) {
      prefix = prefix.empty() ? part : prefix + "." + part;
      if (!node.IsMap() || !node[part]) throwDataError(path, prefix, "missing section");
      node = node[part];
    }
  }
  if (!node.IsMap()) throwDataError(path, prefix, "must be a map");
  const Reader r(path, prefix);
  checkKeys(node, r,
            {"gaussian", "material_noise", "max_incidence_deg", "max_sigma_m", "min_depth_m", "max_depth_m", "quantize",
             "edge_smearing", "materials"});

  DepthNoiseParams p = defaults;
  p.gaussian = r.boolean(node, "gaussian", p.gaussian);
  p.material_noise = r.boolean(node, "material_noise", p.material_noise);
  p.max_incidence_rad = r.number(node, "max_incidence_deg", p.max_incidence_rad / kDegToRad) * kDegToRad;
  p.max_sigma_m = r.number(node, "max_sigma_m", p.max_sigma_m);
  p.min_depth_m = r.number(node, "min_depth_m", p.min_depth_m);
  p.max_depth_m = r.number(node, "max_depth_m", p.max_depth_m);
  p.quantize = r.boolean(node, "quantize", p.quantize);

  if (const YAML::Node e = node["edge_smearing"]) {
    const Reader re = r.child("edge_smearing");
    if (!e.IsMap()) throwDataError(path, re.field(""), "must be a map");
    checkKeys(e, re, {"enabled", "jump_m", "slope_factor", "width_px", "max_weight", "probability"});
    p.edges.enabled = re.boolean(e, "enabled", p.edges.enabled);
    p.edges.jump_m = re.number(e, "jump_m", p.edges.jump_m);
    p.edges.slope_factor = re.number(e, "slope_factor", p.edges.slope_factor);
    p.edges.width_px = re.integer(e, "width_px", p.edges.width_px);
    p.edges.max_weight = re.number(e, "max_weight", p.edges.max_weight);
    p.edges.probability = re.number(e, "probability", p.edges.probability);
  }
  if (const YAML::Node ms = node["materials"]) {
    if (!ms.IsSequence()) throwDataError(path, r.field("materials"), "must be a list");
    p.materials.clear();
    for (size_t i = 0; i < ms.size(); ++i) {
      const YAML::Node m = ms[i];
      const Reader rm = r.child("materials[" + std::to_string(i) + "]");
      if (!m.IsMap()) throwDataError(path, rm.field(""), "must be a map");
      checkKeys(m, rm, {"name", "tau_abs_m", "tau_rel", "dropout_prob", "specular_dropout_prob", "specular_lobe_deg"});
      MaterialNoise mat;
      if (m["name"]) mat.name = m["name"].as<std::string>();
      mat.tau_abs_m = rm.number(m, "tau_abs_m", 0.0);
      mat.tau_rel = rm.number(m, "tau_rel", 0.0);
      mat.dropout_prob = rm.number(m, "dropout_prob", 0.0);
      mat.specular_dropout_prob = rm.number(m, "specular_dropout_prob", 0.0);
      mat.specular_lobe_rad = rm.number(m, "specular_lobe_deg", mat.specular_lobe_rad / kDegToRad) * kDegToRad;
      p.materials.push_back(mat);
    }
  }
  p.validate(path);
  return p;
}

nlohmann::json toJson(const DepthNoiseParams& p) {
  nlohmann::json mats = nlohmann::json::array();
  for (const MaterialNoise& m : p.materials)
    mats.push_back({{"name", m.name},
                    {"tau_abs_m", m.tau_abs_m},
                    {"tau_rel", m.tau_rel},
                    {"dropout_prob", m.dropout_prob},
                    {"specular_dropout_prob", m.specular_dropout_prob},
                    {"specular_lobe_deg", m.specular_lobe_rad / kDegToRad}});
  nlohmann::json j = {{"gaussian", p.gaussian},
                      {"material_noise", p.material_noise},
                      {"max_incidence_deg", p.max_incidence_rad / kDegToRad},
                      {"max_sigma_m", p.max_sigma_m},
                      {"min_depth_m", p.min_depth_m},
                      {"quantize", p.quantize},
                      {"edge_smearing",
                       {{"enabled", p.edges.enabled},
                        {"jump_m", p.edges.jump_m},
                        {"slope_factor", p.edges.slope_factor},
                        {"width_px", p.edges.width_px},
                        {"max_weight", p.edges.max_weight},
                        {"probability", p.edges.probability}}},
                      {"materials", mats}};
  j["max_depth_m"] = std::isfinite(p.max_depth_m) ? nlohmann::json(p.max_depth_m) : nlohmann::json(nullptr);
  return j;
}

}  // namespace probgrasp::sensor
