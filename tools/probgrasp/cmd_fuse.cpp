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
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/mesh.hpp"
#include "probgrasp/fusion/surface_io.hpp"
#include "probgrasp/fusion/tracking.hpp"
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
  std::string spec, out_cloud, out_volume, out_mesh, out_npz, out, frames, sigma_unit = "truncation";
  FusionCliOptions fusion;
  bool ascii = false;
  std::string track = "none", out_poses;  // issue 18: frame-to-model tracking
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
  if (o.out_cloud.empty() && o.out_volume.empty() && o.out_mesh.empty() && o.out_npz.empty())
    throwUsageError("--out-cloud", "give at least one of --out-cloud, --out-volume, --out-mesh, --out-npz");
  refuseSameOutputs({{"--out-cloud", o.out_cloud},
                     {"--out-volume", o.out_volume},
                     {"--out-mesh", o.out_mesh},
                     {"--out-npz", o.out_npz},
                     {"--out-poses", o.out_poses},
                     {"--out", o.out}});
  const io::DatasetSpec spec = io::parseDatasetSpec(o.spec);
  auto seq = io::openDataset(spec);
  fusion::FusionParams p = resolveFusionParams(spec, *seq, o.fusion, g);
  // As `replay`: without --bounds or a config box, a dataset's suggested workspace.
  const std::string bounds_source = applyDatasetWorkspace(p, *seq, o.fusion);
  const auto noise = sensor::resolveNoiseModel(p.sensor, configDir());
  const auto [first, last] = parseFrames(o.frames);
  if (seq->size() == 0) throwDataError(spec.canonical(), "frames", "the dataset has no frames");
  // A range beyond the sequence is a mistake to report, not to clamp silently.
  if (last != static_cast<size_t>(-1) && last > seq->size())
    throwUsageError("--frames", o.frames + " ends beyond the sequence's " + std::to_string(seq->size()) + " frames");
  if (first >= std::min(last, seq->size()))
    throwUsageError("--frames", "'" + o.frames + "' selects no frame (the sequence has " + std::to_string(seq->size()) +
                                    " frames)");
  const fusion::Tracking track = parseTrackFlag(o.track, *seq, spec);
  const bool has_poses = fusion::sequenceHasPoses(*seq);
  if (track != fusion::Tracking::None && p.refine_poses != fusion::PoseRefinement::None)
    throwUsageError("--track", "--track icp already refines given poses: drop --refine-poses");
  if (!o.out_poses.empty() && track == fusion::Tracking::None)
    throwUsageError("--out-poses", "needs --track icp (without tracking the poses are the dataset's)");

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<fusion::TrackedFrame> tracked;
  fusion::FusionResult r = track == fusion::Tracking::None
                               ? fusion::fuseSequence(*seq, p, *noise, &g.timer, first, last)
                               : fusion::fuseSequenceTracked(*seq, p, *noise, fusion::TrackerParams{}, has_poses,
                                                             tracked, &g.timer, first, last);
  const auto t1 = std::chrono::steady_clock::now();
  if (!o.out_poses.empty()) writeFileAtomically(o.out_poses, fusion::tumTrajectory(tracked));
  std::vector<fusion::SurfacePoint> points;
  if (!o.out_cloud.empty()) {
    StageTimer::Scope s(&g.timer, "extract");
    points = r.integrator->extractSurface({});
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::string cloud_format, mesh_format;
  OutputSet outputs;  // cloud, volume, mesh, npz and summary appear together or not at all
  {
    StageTimer::Scope s(&g.timer, "write");
    if (!o.out_cloud.empty())
      cloud_format =
          o.sigma_unit == "m"
              ? writeSurfaceCloud(o.out_cloud, fusion::sigmaInMetres(points, r.integrator->params().truncation_m),
                                  o.ascii, fusion::SigmaUnit::Metres)
              : writeSurfaceCloud(o.out_cloud, points, o.ascii);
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
  const FusionPreset preset = choosePreset(spec, *seq, o.fusion);
  j["preset"] = {{"name", preset.name}, {"source", preset.source}, {"file", preset.file}};
  // The pixels fused and, per reason, those cut (pixel_mask.hpp): the depth range's two
  // limits, no normal, beyond the max incidence, unusable sigma.
  j["pixel_counts"] = r.integrator->pixelCounts().toJson();
  j["sensor_limits"] = noise->limits().toJson();
  j["noise_model"] = {{"name", noise->name()}, {"parameters", noise->parameters()}};
  const size_t lastf = std::min(last, seq->size());
  j["frames"] = {{"first", first}, {"last", lastf}, {"fused", r.frames_fused}, {"sequence_size", seq->size()}};
  if (!o.out_cloud.empty()) j["points"] = points.size();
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
  j["track"] = fusion::trackingName(track);
  j["poses_given"] = has_poses;
  if (track != fusion::Tracking::None) {
    // Per frame: status (first | ok | lost: why), finest-level inliers and point-to-plane
    // RMS [m] before / after, ICP steps, ray cast + ICP time [ms].
    nlohmann::json tf = nlohmann::json::array();
    size_t lost = 0;
    double time_sum = 0;
    for (const auto& f : tracked) {
      tf.push_back(f.toJson());
      lost += f.tracked ? 0 : 1;
      time_sum += f.time_ms;
    }
    j["tracking"] = {{"frames", tf},
                     {"lost_frames", lost},
                     {"mean_time_ms", tracked.empty() ? 0.0 : time_sum / tracked.size()},
                     {"reported_poses_refined", has_poses}};
    if (!o.out_poses.empty()) j["outputs_poses"] = o.out_poses;
  }
  j["memory"] = {
      {"bytes", r.integrator->memoryBytes()},
      {"allocated_voxels", r.integrator->allocatedVoxels()},
      {"bytes_per_allocated_voxel",
       r.integrator->allocatedVoxels() ? double(r.integrator->memoryBytes()) / r.integrator->allocatedVoxels() : 0.0},
      {"limit_bytes", static_cast<std::uint64_t>(p.memory_limit_bytes)}};
  j["elapsed_ms"] = {{"fuse_total", ms(t0, t1)},
                     {"integrate_per_frame", r.frames_fused ? ms(t0, t1) / r.frames_fused : 0.0},
                     {"extract", ms(t1, t2)}};
  j["outputs"] = nlohmann::json::object();
  if (!o.out_cloud.empty())
    j["outputs"] = {{"cloud", o.out_cloud}, {"cloud_format", cloud_format}, {"cloud_sigma_unit", o.sigma_unit}};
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
                  "Surface points (x y z nx ny nz sigma weight): PLY, or binary PCD when the name ends in .pcd "
                  "[none; at least one --out-* output is required]");
  sub->add_option("--out-volume", o->out_volume, "Volume file (.pgv, versioned binary) [none]");
  sub->add_option("--out-mesh", o->out_mesh,
                  "Marching-cubes mesh: PLY, or Wavefront OBJ when the name ends in .obj [none]");
  sub->add_option("--out-npz", o->out_npz,
                  "Dense grid for numpy.load: float32 (nx,ny,nz) mu [xi units], W, sigma = sqrt(1/W) (+ tau_sq, v "
                  "for proposed), box_m, origin_m, voxel_size_m, truncation_m [m] [none]");
  addFusionOptions(sub, o->fusion, /*with_variant=*/true);
  sub->add_option("--track", o->track,
                  "Camera tracking: none | icp (frame-to-model point-to-plane ICP on a 3-level pyramid; refines the "
                  "dataset's poses when it has them, else estimates them from the first frame = identity)")
      ->capture_default_str();
  sub->add_option("--out-poses", o->out_poses,
                  "With --track icp: the tracked trajectory in TUM format (t tx ty tz qx qy qz qw) [s, m]; lost "
                  "frames left out [none]");
  sub->add_option("--frames", o->frames, "Frame range A:B, first inclusive, last exclusive (default all)");
  sub->add_option("--sigma-unit", o->sigma_unit,
                  "Unit of the cloud's sigma column: truncation (sigma / truncation_m, as extracted, eq 53-54) or m "
                  "(metres); the file's header states it")
      ->check(CLI::IsMember({"truncation", "m"}))
      ->capture_default_str();
  sub->add_flag("--ascii", o->ascii, "Write ASCII PLY instead of binary little endian");
  sub->add_option("--out", o->out, "Write the JSON summary here instead of stdout");
  sub->callback([o, &g] { setAction([o, &g] { runFuse(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(fuse, registerFuse);

}  // namespace probgrasp::cli
