// `probgrasp fuse SPEC --variant V --out-cloud C.ply ...` (CLI.md): parse flags into
// FusionParams, call fusion::fuseSequence, write the cloud / volume / mesh, print JSON.
#include <chrono>
#include <filesystem>
#include <fstream>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "fuse_exports.hpp"
#include "fuse_options.hpp"
#include "output_commit.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/mesh.hpp"
#include "probgrasp/fusion/surface_io.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#ifdef PROBGRASP_HAS_SYNTH
#include "probgrasp/synth/synth.hpp"
#endif

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct FuseOptions {
  std::string spec, out_cloud, out_volume, out_mesh, out_npz, out, frames;
  FusionCliOptions fusion;
  bool ascii = false;
};

std::pair<size_t, size_t> parseFrames(const std::string& text) {
  if (text.empty()) return {0, static_cast<size_t>(-1)};
  const auto colon = text.find(':');
  if (colon == std::string::npos) throwUsageError("--frames", "expected A:B (first inclusive, last exclusive)");
  auto num = [&](const std::string& s, size_t fallback) -> size_t {
    if (s.empty()) return fallback;
    try {
      size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used != s.size() || v < 0) throw std::invalid_argument(s);
      return static_cast<size_t>(v);
    } catch (const std::exception&) {
      throwUsageError("--frames", "'" + s + "' is not a frame index");
    }
  };
  return {num(text.substr(0, colon), 0), num(text.substr(colon + 1), static_cast<size_t>(-1))};
}

void runFuse(const FuseOptions& o, GlobalOptions& g) {
  const io::DatasetSpec spec = io::parseDatasetSpec(o.spec);
  auto seq = io::openDataset(spec);
  fusion::FusionParams p = resolveFusionParams(spec, *seq, o.fusion, g);
  // As `replay`: without --bounds or a config box, a dataset's suggested workspace.
  const std::string bounds_source = applyDatasetWorkspace(p, *seq, o.fusion);
  const auto noise = sensor::resolveNoiseModel(p.sensor, configDir());
  const auto [first, last] = parseFrames(o.frames);

  const auto t0 = std::chrono::steady_clock::now();
  fusion::FusionResult r = fusion::fuseSequence(*seq, p, *noise, &g.timer, first, last);
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<fusion::SurfacePoint> points;
  {
    StageTimer::Scope s(&g.timer, "extract");
    points = r.integrator->extractSurface({});
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::string cloud_format, mesh_format;
  OutputSet outputs;  // cloud, volume, mesh, npz and summary appear together or not at all
  {
    StageTimer::Scope s(&g.timer, "write");
    cloud_format = writeSurfaceCloud(o.out_cloud, points, o.ascii);
    if (!o.out_volume.empty()) fusion::saveVolume(r.integrator->volume(), o.out_volume);
    if (!o.out_mesh.empty()) {
      const fusion::MeshResult mesh = fusion::extractMesh(r.integrator->volume(), r.integrator->params(), {});
      mesh_format = writeMesh(o.out_mesh, mesh, o.ascii);
    }
    if (!o.out_npz.empty()) writeVolumeNpz(o.out_npz, r.integrator->volume());
  }
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };

  nlohmann::json j;
  j["command"] = "fuse";
  j["dataset"] = spec.canonical();
  j["variant"] = fusion::variantName(p.variant);
  j["parameters"] = r.integrator->params().toJson();
  j["bounds_source"] = bounds_source.empty() ? "auto" : bounds_source;
  j["noise_model"] = {{"name", noise->name()}, {"parameters", noise->parameters()}};
  const size_t lastf = std::min(last, seq->size());
  j["frames"] = {{"first", first}, {"last", lastf}, {"fused", r.frames_fused}, {"sequence_size", seq->size()}};
  j["points"] = points.size();
  j["refine_poses"] = fusion::poseRefinementName(p.refine_poses);
  if (p.refine_poses != fusion::PoseRefinement::None) {
    // Per fused frame: the correction applied to the reported pose (camera-centre shift [m],
    // rotation angle [rad]), the ICP inliers and point-to-plane RMS before / after [m].
    nlohmann::json pc = nlohmann::json::array();
    double max_t = 0, max_r = 0;
    size_t refined = 0;
    for (const auto& c : r.pose_corrections) {
      pc.push_back(c.toJson());
      max_t = std::max(max_t, c.translation_m);
      max_r = std::max(max_r, c.rotation_rad);
      refined += c.refined ? 1 : 0;
    }
    j["pose_corrections"] = pc;
    j["pose_refinement"] = {{"frames_refined", refined}, {"max_translation_m", max_t}, {"max_rotation_rad", max_r}};
  }
  j["memory"] = {
      {"bytes", r.integrator->memoryBytes()},
      {"allocated_voxels", r.integrator->allocatedVoxels()},
      {"bytes_per_allocated_voxel",
       r.integrator->allocatedVoxels() ? double(r.integrator->memoryBytes()) / r.integrator->allocatedVoxels() : 0.0},
      {"limit_bytes", p.memory_limit_bytes}};
  j["elapsed_ms"] = {{"fuse_total", ms(t0, t1)},
                     {"integrate_per_frame", r.frames_fused ? ms(t0, t1) / r.frames_fused : 0.0},
                     {"extract", ms(t1, t2)}};
  j["outputs"] = {{"cloud", o.out_cloud}, {"cloud_format", cloud_format}};
  if (!o.out_volume.empty()) j["outputs"]["volume"] = o.out_volume;
  if (!o.out_mesh.empty()) {
    j["outputs"]["mesh"] = o.out_mesh;
    j["outputs"]["mesh_format"] = mesh_format;
  }
  if (!o.out_npz.empty()) j["outputs"]["npz"] = o.out_npz;
  commitWithSummary(outputs, j, o.out, g);
}

void registerFuse(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<FuseOptions>();
  auto* sub = app.add_subcommand("fuse", "Fuse a depth sequence into a TSDF with one variant (thesis ch. 3)");
  sub->add_option("spec", o->spec, "Dataset spec KIND:PATH[?k=v...] (robi:, dir:, bag:, synth:)")->required();
  sub->add_option("--out-cloud", o->out_cloud,
                  "Surface points (x y z nx ny nz sigma weight): PLY, or binary PCD when the name ends in .pcd")
      ->required();
  sub->add_option("--out-volume", o->out_volume, "Volume file (.pgv, versioned binary) [none]");
  sub->add_option("--out-mesh", o->out_mesh,
                  "Marching-cubes mesh: PLY, or Wavefront OBJ when the name ends in .obj [none]");
  sub->add_option("--out-npz", o->out_npz,
                  "Dense grid for numpy.load: float32 (nx,ny,nz) mu [xi units], W, sigma = sqrt(1/W) (+ tau_sq, v "
                  "for proposed), box_m, origin_m, voxel_size_m, truncation_m [m] [none]");
  addFusionOptions(sub, o->fusion, /*with_variant=*/true);
  sub->add_option("--frames", o->frames, "Frame range A:B, first inclusive, last exclusive (default all)");
  sub->add_flag("--ascii", o->ascii, "Write ASCII PLY instead of binary little endian");
  sub->add_option("--out", o->out, "Write the JSON summary here instead of stdout");
  sub->callback([o, &g] { setAction([o, &g] { runFuse(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(fuse, registerFuse);

}  // namespace probgrasp::cli
