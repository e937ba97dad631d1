// ROBI camera files: cam/<Sensor>_DEPTH.yml (plain YAML map, see datasets/robi/cam).
#include <cmath>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "file_util.hpp"
#include "probgrasp/core/error.hpp"
#include "robi_common.hpp"

namespace fs = std::filesystem;

namespace probgrasp::io::detail {

Intrinsics readRobiCameraFile(const fs::path& path) {
  const std::string text = readTextFile(path, "camera file");
  const std::string src = path.string();
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throwDataError(src, "line " + std::to_string(e.mark.line + 1), "invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throwDataError(src, "", "expected a YAML map of camera parameters");
  auto number = [&](const char* key) -> double {
    const YAML::Node n = root[key];
    if (!n) throwDataError(src, key, "missing");
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      throwDataError(src, key, "not a number");
    }
  };
  auto integer = [&](const char* key) -> int {
    const double v = number(key);
    if (v != std::floor(v) || std::abs(v) > 1e6) throwDataError(src, key, "must be a whole number of pixels");
    return static_cast<int>(v);
  };
  Intrinsics k;
  k.width = integer("width");
  k.height = integer("height");
  k.fx = number("fx");
  k.fy = number("fy");
  k.cx = number("cx");
  k.cy = number("cy");
  const double unit_mm = number("depth_unit");
  if (!std::isfinite(unit_mm) || unit_mm <= 0)
    throwDataError(src, "depth_unit",
                   "must be a positive number of millimetres per count, got " + std::to_string(unit_mm));
  k.depth_unit_m = unit_mm / 1000.0;  // ROBI: depth_unit is millimetres per count
  if (root["depth_unit_m"]) {
    const double unit_m = number("depth_unit_m");
    if (!(std::abs(unit_m - k.depth_unit_m) <= 1e-9 * k.depth_unit_m))
      throwDataError(src, "depth_unit_m", "disagrees with depth_unit (mm per count)");
    k.depth_unit_m = unit_m;
  }
  k.validate(src);
  return k;
}

std::string robiCameraYaml(const Intrinsics& k) {
  std::ostringstream ss;
  ss.precision(17);
  ss << "depth_unit: " << k.depth_unit_m * 1000.0 << "\n"
     << "width: " << k.width << "\n"
     << "height: " << k.height << "\n"
     << "fx: " << k.fx << "\n"
     << "fy: " << k.fy << "\n"
     << "cx: " << k.cx << "\n"
     << "cy: " << k.cy << "\n"
     << "# probgrasp extension: the unit in metres, exactly (depth_unit above is mm per count)\n"
     << "depth_unit_m: " << k.depth_unit_m << "\n";
  return ss.str();
}

std::string robiNoiseModel(const std::string& sensor) {
  if (sensor == "Ensenso") return "ensenso";
  if (sensor == "RealSense") return "d435";
  return "";
}

}  // namespace probgrasp::io::detail
