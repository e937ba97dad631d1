// `probgrasp raycast --volume F.pgv --intrinsics K.yaml|K.json --pose P.txt --out D.png`
// or `--spec S --frame K` (intrinsics and pose of frame K of any dataset) (CLI.md): render
// a fused volume's depth (16-bit PNG, mm by default) at a camera pose.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "output_commit.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/io/dataset_spec.hpp"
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
  std::string spec;  ///< --spec: the view of frame `frame` of this dataset
  long long frame = -1;
  double depth_unit_m = 0.001;
  fusion::RaycastParams params;
};

void runRaycast(const RaycastOptions& o, GlobalOptions& g) {
  refuseInvertedRange("--min-depth", o.params.min_depth_m, "--max-depth", o.params.max_depth_m);
  refuseSameOutputs({{"--out", o.out}, {"--out-json", o.out_json}});
  const bool from_spec = !o.spec.empty();
  if (from_spec && (!o.intrinsics.empty() || !o.pose.empty()))
    throwUsageError("--spec", "takes the intrinsics and pose from the dataset: give no --intrinsics / --pose");
  if (from_spec != (o.frame >= 0)) throwUsageError(from_spec ? "--frame" : "--spec", "--spec and --frame go together");
  if (!from_spec && (o.intrinsics.empty() || o.pose.empty()))
    throwUsageError(o.intrinsics.empty() ? "--intrinsics" : "--pose",
                    "required (or --spec S --frame K for a dataset's view)");
  const auto vol = fusion::loadVolume(o.volume);
  Intrinsics k;
  Transform T_W_C;
  if (from_spec) {
    const auto seq = io::openDataset(o.spec);
    if (static_cast<size_t>(o.frame) >= seq->size())
      throwUsageError("--frame", std::to_string(o.frame) + " is not a frame of " + o.spec + " (" +
                                     std::to_string(seq->size()) + " frames, 0-based)");
    k = seq->intrinsics();
    T_W_C = seq->frame(static_cast<size_t>(o.frame)).T_W_C;
  } else {
    k = readIntrinsics(o.intrinsics);
    T_W_C = readPose(o.pose);
  }
  // PNG counts coarser than the voxels throw away resolution the volume has.
  if (o.depth_unit_m > vol->voxelSize())
    spdlog::warn("raycast: --depth-unit {} m is coarser than the volume's {} m voxels (try --depth-unit 0.0001)",
                 o.depth_unit_m, vol->voxelSize());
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
  if (from_spec) {
    j["spec"] = o.spec;
    j["frame"] = o.frame;
  }
  if (r.hits == 0) {
    // Nothing of the volume is in view (wrong pose, bounds, depth range or --min-weight).
    const std::string w =
        "no ray hit the surface: the depth image is empty (check the pose, --min-depth/--max-depth "
        "and --min-weight)";
    spdlog::warn("raycast: {}", w);
    j["warnings"] = nlohmann::json::array({w});
  }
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
  auto* sub = app.add_subcommand(
      "raycast",
      "Render depth from a fused volume at a camera pose, or at the view of frame K of a dataset (--spec S --frame K)");
  sub->add_option("--volume", o->volume, "Volume file written by fuse --out-volume (.pgv)")->required();
  sub->add_option("--intrinsics", o->intrinsics,
                  "Intrinsics YAML or JSON: width height fx fy cx cy [px] (required unless --spec)");
  sub->add_option("--pose", o->pose,
                  "Camera pose T_W_C: 4x4 row-major or x y z qx qy qz qw [m] (required unless --spec)");
  sub->add_option("--spec", o->spec,
                  "Dataset spec (any kind): render the view of its frame --frame with its intrinsics and pose "
                  "(instead of --intrinsics / --pose)");
  sub->add_option("--frame", o->frame, "Frame index of --spec, 0-based, < the dataset's frames")
      ->check(CLI::Range(0LL, (1LL << 40)));
  sub->add_option("--out", o->out, "Depth PNG, 16-bit counts of --depth-unit")->required();
  sub->add_option("--depth-unit", o->depth_unit_m,
                  "Metres per PNG count [m], finite, in (0, 1]; e.g. 0.0001 (0.1 mm, up to 6.5 m) for sub-millimetre "
                  "volumes (a warning when coarser than the voxels); depths beyond 65535 counts become 0 and are "
                  "counted in clipped_pixels")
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
