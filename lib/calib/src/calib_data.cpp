// Hand-eye inputs: cal_data.yaml lists or same-stem image/pose folders, pose files,
// camera intrinsics YAML; and the directory pipeline behind `probgrasp handeye`.
#include "probgrasp/calib/calib_data.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>
#include <opencv2/calib3d.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::calib {
namespace fs = std::filesystem;
namespace {

YAML::Node loadYaml(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throwDataError(path, "", "cannot open");
  } catch (const YAML::Exception& e) {
    throwDataError(path, "", std::string("invalid YAML: ") + e.what());
  }
}

double number(const YAML::Node& n, const std::string& key, const std::string& path) {
  if (!n[key]) throwDataError(path, key, "missing");
  try {
    const double v = n[key].as<double>();
    if (!std::isfinite(v)) throwDataError(path, key, "not finite");
    return v;
  } catch (const YAML::Exception&) {
    throwDataError(path, key, "not a number");
  }
}

Transform fromNumbers(const std::vector<double>& v, const std::string& path) {
  for (double x : v)
    if (!std::isfinite(x)) throwDataError(path, "", "non-finite number");
  if (v.size() == 16) {
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[static_cast<size_t>(i)];
    return makeRigidTransform(m, path, "4x4");
  }
  if (v.size() == 7)
    return transformFromXyzQuat({v[0], v[1], v[2]}, {v[3], v[4], v[5], v[6]}, path, "x y z qx qy qz qw");
  if (v.size() == 6) {
    const Eigen::Vector3d r(v[3], v[4], v[5]);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (r.norm() > 0) R = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
    return makeRigidTransform(R, {v[0], v[1], v[2]}, path, "x y z rx ry rz");
  }
  throwDataError(
      path, "",
      "expected 16 (4x4), 7 (x y z qx qy qz qw) or 6 (x y z rx ry rz) numbers, got " + std::to_string(v.size()));
}

bool isImage(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff";
}

}  // namespace

std::vector<CalibrationPair> listCalibrationPairs(const std::string& dir) {
  if (!fs::is_directory(dir)) throwDataError(dir, "", "not a folder");
  std::vector<CalibrationPair> pairs;
  const fs::path list = fs::path(dir) / "cal_data.yaml";
  if (fs::exists(list)) {
    const YAML::Node root = loadYaml(list.string());
    const YAML::Node data = root["data"];
    if (!data || !data.IsSequence()) throwDataError(list.string(), "data", "missing or not a list");
    for (size_t i = 0; i < data.size(); ++i) {
      const std::string field = "data[" + std::to_string(i) + "]";
      if (!data[i]["image"] || !data[i]["pose"]) throwDataError(list.string(), field, "needs image and pose");
      CalibrationPair p{(fs::path(dir) / data[i]["image"].as<std::string>()).string(),
                        (fs::path(dir) / data[i]["pose"].as<std::string>()).string()};
      if (!fs::exists(p.image)) throwDataError(list.string(), field + ".image", p.image + " does not exist");
      if (!fs::exists(p.pose)) throwDataError(list.string(), field + ".pose", p.pose + " does not exist");
      pairs.push_back(p);
    }
    return pairs;
  }
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && isImage(e.path())) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  for (const auto& img : images) {
    const fs::path stem = img.parent_path() / img.stem();
    std::string pose;
    for (const char* ext : {".yaml", ".yml", ".txt", ".pose.txt"})
      if (fs::exists(stem.string() + ext)) {
        pose = stem.string() + ext;
        break;
      }
    if (pose.empty()) throwDataError(img.string(), "pose", "no pose file " + stem.string() + ".{yaml,txt,pose.txt}");
    pairs.push_back({img.string(), pose});
  }
  if (pairs.empty()) throwDataError(dir, "", "no cal_data.yaml and no images");
  return pairs;
}

Transform readPoseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwDataError(path, "", "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // Plain text of numbers (commas, spaces, newlines) first.
  {
    std::string t = text;
    std::replace(t.begin(), t.end(), ',', ' ');
    std::istringstream ns(t);
    std::vector<double> v;
    std::string tok;
    bool all_numbers = true;
    while (ns >> tok) {
      if (tok[0] == '#') {
        std::getline(ns, tok);
        continue;
      }
      try {
        size_t used = 0;
        v.push_back(std::stod(tok, &used));
        if (used != tok.size()) all_numbers = false;
      } catch (const std::exception&) {
        all_numbers = false;
      }
      if (!all_numbers) break;
    }
    if (all_numbers) return fromNumbers(v, path);
  }
  const YAML::Node n = loadYaml(path);
  if (n.IsSequence()) {
    std::vector<double> v;
    for (const auto& row : n) {
      if (row.IsSequence())
        for (const auto& x : row) v.push_back(x.as<double>());
      else
        v.push_back(row.as<double>());
    }
    return fromNumbers(v, path);
  }
  if (!n.IsMap()) throwDataError(path, "", "expected a pose map or list of numbers");
  if (n["matrix"]) {
    std::vector<double> v;
    for (const auto& row : n["matrix"]) {
      if (row.IsSequence())
        for (const auto& x : row) v.push_back(x.as<double>());
      else
        v.push_back(row.as<double>());
    }
    if (v.size() != 16) throwDataError(path, "matrix", "expected 4x4");
    return fromNumbers(v, path);
  }
  const double x = number(n, "x", path), y = number(n, "y", path), z = number(n, "z", path);
  if (n["qw"])
    return fromNumbers(
        {x, y, z, number(n, "qx", path), number(n, "qy", path), number(n, "qz", path), number(n, "qw", path)}, path);
  if (n["rx"]) return fromNumbers({x, y, z, number(n, "rx", path), number(n, "ry", path), number(n, "rz", path)}, path);
  throwDataError(path, "", "expected qx qy qz qw or rx ry rz (axis-angle, rad) or matrix");
}

CameraCalibration readCameraIntrinsics(const std::string& path) {
  YAML::Node n = loadYaml(path);
  if (n.IsMap() && n["intrinsics"] && n["intrinsics"].IsMap()) n = n["intrinsics"];
  if (!n.IsMap()) throwDataError(path, "", "expected a map with fx fy cx cy");
  CameraCalibration c;
  c.k.fx = number(n, "fx", path);
  c.k.fy = number(n, "fy", path);
  c.k.cx = number(n, "cx", path);
  c.k.cy = number(n, "cy", path);
  // Whole pixels, checked before the cast (a double beyond int's range is undefined).
  const auto pixels = [&](const char* key) {
    const double v = number(n, key, path);
    if (!(v >= 1 && v <= 1e6) || v != std::floor(v))
      throwDataError(path, key, "must be a whole number of pixels in [1, 1000000], got " + n[key].as<std::string>());
    return static_cast<int>(v);
  };
  if (n["width"]) c.k.width = pixels("width");
  if (n["height"]) c.k.height = pixels("height");
  for (const char* key : {"fx", "fy"})
    if (number(n, key, path) <= 0) throwDataError(path, key, "must be positive [px]");
  if (n["distortion"]) {
    if (!n["distortion"].IsSequence()) throwDataError(path, "distortion", "expected a list k1 k2 p1 p2 [k3]");
    for (const auto& d : n["distortion"]) c.distortion.push_back(d.as<double>());
    if (c.distortion.size() < 4) throwDataError(path, "distortion", "expected at least k1 k2 p1 p2");
  }
  return c;
}

HandEyeRunResult calibrateHandEyeFromDirectory(const std::string& dir, const TargetSpec& target,
                                               const CameraCalibration& camera, const HandEyeParams& params) {
  if (!targetTypeAvailable(target.type)) throwUsageError("target", "this build cannot detect " + target.text);
  HandEyeRunResult run;
  std::vector<HandEyeObservation> views;
  Intrinsics k = camera.k;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  for (const auto& pair : listCalibrationPairs(dir)) {
    const Transform T_B_E = readPoseFile(pair.pose);
    const GrayImage img = readGrayImage(pair.image);
    if (k.width == 0) k.width = img.width(), k.height = img.height();
    auto det = detectTarget(target, img);
    if (!det) {
      spdlog::warn("{}: target {} not found; image skipped", pair.image, target.text);
      run.rejected.push_back(pair.image);
      continue;
    }
    if (!camera.distortion.empty()) {  // remove lens distortion once; everything after is pinhole
      std::vector<cv::Point2d> in, out;
      for (const auto& p : det->image_points) in.emplace_back(p.x(), p.y());
      cv::undistortPoints(in, out, K, camera.distortion, cv::noArray(), K);
      for (size_t i = 0; i < out.size(); ++i) det->image_points[i] = {out[i].x, out[i].y};
    }
    views.push_back({pair.image, T_B_E, det->image_points, det->object_points});
  }
  run.result = calibrateHandEye(views, k, params);
  return run;
}

}  // namespace probgrasp::calib
