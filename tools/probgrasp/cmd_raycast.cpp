// `probgrasp raycast --volume F.pgv --intrinsics K.yaml|K.json --pose P.txt --out D.png`
// (CLI.md): render a fused volume's depth (16-bit PNG, mm by default) at a camera pose.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_common.hpp"
#include "output_commit.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/io/depth_png.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

nlohmann::json yamlScalarsToJson(const YAML::Node& n) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    if (!kv.second.IsScalar()) continue;
    try {
      j[key] = kv.second.as<double>();
    } catch (const YAML::Exception&) {
      j[key] = kv.second.as<std::string>();
    }
  }
  return j;
}

Intrinsics readIntrinsics(const std::string& path) {
  if (!fs::exists(path)) throwDataError(path, "", "intrinsics file not found");
  nlohmann::json j;
  if (fs::path(path).extension() == ".json") {
    std::ifstream in(path);
    try {
      in >> j;
    } catch (const std::exception& e) {
      throwDataError(path, "", std::string("invalid JSON: ") + e.what());
    }
  } else {
    try {
      j = yamlScalarsToJson(YAML::LoadFile(path));
    } catch (const YAML::Exception& e) {
      throwDataError(path, "line " + std::to_string(e.mark.line + 1), "invalid YAML: " + e.msg);
    }
  }
  if (j.contains("intrinsics")) j = j["intrinsics"];
  return intrinsicsFromJson(j, path);
}

/// 16 numbers (4x4 row-major, T_W_C) or 7 numbers (x y z qx qy qz qw).
Transform readPose(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwDataError(path, "", "pose file not found");
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    try {
      size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throwDataError(path, "pose", "'" + tok + "' is not a number");
    }
  }
  if (v.size() == 16) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
    return makeRigidTransform(m, path, "pose");
  }
  if (v.size() == 7) return transformFromXyzQuat({v[0], v[1], v[2]}, {v[3], v[4], v[5], v[6]}, path, "pose");
  throwDataError(path, "pose",
                 "expected 16 numbers (4x4 T_W_C) or 7 (x y z qx qy qz qw), got " + std::to_string(v.size()));
}

struct RaycastOptions {
  std::string volume, intrinsics, pose, out, out_json;
  double depth_unit_m = 0.001;
  fusion::RaycastParams params;
};

void runRaycast(const RaycastOptions& o, GlobalOptions& g) {
  refuseInvertedRange("--min-depth", o.params.min_depth_m, "--max-depth", o.params.max_depth_m);
  refuseSameOutputs({{"--out", o.out}, {"--out-json", o.out_json}});
  const auto vol = fusion::loadVolume(o.volume);
  const Intrinsics k = readIntrinsics(o.intrinsics);
  const Transform T_W_C = readPose(o.pose);
  fusion::RaycastResult r;
  {
    StageTimer::Scope s(&g.timer, "raycast");
    r = fusion::raycast(*vol, k, T_W_C, o.params);
  }
  OutputSet outputs;  // the depth PNG and the JSON appear together or not at all
  const size_t clipped = io::writeDepthPng(r.depth, o.out, o.depth_unit_m);
  nlohmann::json j;
  j["command"] = "raycast";
  j["volume"] = o.volume;
  j["variant"] = vol->metadata.value("variant", "");
  j["width"] = k.width;
  j["height"] = k.height;
  j["hits"] = r.hits;
  j["hit_fraction"] = double(r.hits) / (double(k.width) * k.height);
  j["depth_unit_m"] = o.depth_unit_m;
  j["clipped_pixels"] = clipped;
  j["parameters"] = {{"min_depth_m", o.params.min_depth_m},
                     {"max_depth_m", o.params.max_depth_m},
                     {"min_weight", o.params.min_weight},
                     {"step_voxels", o.params.step_voxels}};
  j["output"] = o.out;
  commitWithSummary(outputs, j, o.out_json, g);
}

void registerRaycast(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<RaycastOptions>();
  auto* sub = app.add_subcommand("raycast", "Render depth from a fused volume at a camera pose");
  sub->add_option("--volume", o->volume, "Volume file written by fuse --out-volume (.pgv)")->required();
  sub->add_option("--intrinsics", o->intrinsics, "Intrinsics YAML or JSON: width height fx fy cx cy [px]")->required();
  sub->add_option("--pose", o->pose, "Camera pose T_W_C: 4x4 row-major or x y z qx qy qz qw [m]")->required();
  sub->add_option("--out", o->out, "Depth PNG, 16-bit counts of --depth-unit")->required();
  sub->add_option("--depth-unit", o->depth_unit_m, "Metres per PNG count [m], in (0, 1]")
      ->capture_default_str()
      ->check(numberAbove(0, 1));
  sub->add_option("--min-depth", o->params.min_depth_m, "Nearest depth searched [m], >= 0")
      ->capture_default_str()
      ->check(nonNegativeNumber());
  sub->add_option("--max-depth", o->params.max_depth_m, "Farthest depth searched [m], > --min-depth, <= 1000")
      ->capture_default_str()
      ->check(numberAbove(0, 1000));
  sub->add_option("--min-weight", o->params.min_weight, "Voxels with W <= this are ignored [1], >= 0")
      ->capture_default_str()
      ->check(nonNegativeNumber());
  // A step of 0 (or 1e-12) never reaches --max-depth: bounded below.
  sub->add_option("--step", o->params.step_voxels, "March step inside allocated blocks [voxels], in [0.05, 10]")
      ->capture_default_str()
      ->check(numberInRange(0.05, 10));
  sub->add_option("--out-json", o->out_json, "Write the JSON summary here instead of stdout");
  sub->callback([o, &g] { setAction([o, &g] { runRaycast(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(raycast, registerRaycast);

}  // namespace probgrasp::cli
