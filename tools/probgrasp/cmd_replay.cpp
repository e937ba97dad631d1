// `probgrasp replay SPEC --bbox x0,y0,z0,x1,y1,z1 --out T.json` (CLI.md): replays a
// recorded or converted sequence as an online policy would see it. Policy ticks run at
// --rate Hz of sequence time from the first frame's timestamp; at each tick the latest
// frame that arrived since the previous tick is fused (frames in between are skipped, as a
// policy busy with its previous step would miss them; --integrate all fuses them all),
// then grasps are planned on the volume (grasp::planGrasps). The timeline says, per tick,
// what the method knew: best P_fc, candidates, whether a grasp above P_thr exists, and the
// stage timings; the summary says when a grasp first became available.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "fuse_options.hpp"
#include "grasp_options.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/tracking.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/report/report.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct ReplayOptions {
  // "all" by default: the thesis fuses every frame at the sensor rate (4.3.1: "process
  // typical camera clock rates of 30 Hz without having to drop information") and plans at
  // the policy rate; "latest" models a fusion that cannot keep up.
  std::string spec, bbox, out, integrate = "all", report;
  double rate_hz = 5.0;
  std::string track = "none", out_poses;  // issue 18: frame-to-model tracking
  FusionCliOptions fusion;
  GraspCliOptions grasp;  // the names and defaults of `probgrasp grasp`
};

double stageTotal(const StageTimer& t, const std::string& stage) {
  double sum = 0;
  for (double v : t.samples(stage)) sum += v;
  return sum;
}

nlohmann::json boxJson(const Eigen::AlignedBox3d& b) {
  return {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()};
}

void runReplay(const ReplayOptions& o, GlobalOptions& g) {
  if (!(o.rate_hz > 0) || !std::isfinite(o.rate_hz)) throwUsageError("--rate", "must be a positive number of Hz");
  if (o.integrate != "latest" && o.integrate != "all") throwUsageError("--integrate", "expected latest | all");
  const bool fuse_all = o.integrate == "all";
  const Eigen::AlignedBox3d box = parseTargetBox(o.bbox);

  GraspSetup setup;  // exactly as `grasp` resolves it
  resolveGraspSetup(o.grasp, g, setup);
  const grasp::GripperModel& gripper = setup.gripper;

  // The sequence and the fusion parameters (`fuse`'s resolution). Without --bounds or a
  // config box, a dataset that suggests a workspace (synth:tabletop: the Table 9 cube)
  // gets it; otherwise the bounds come from every frame's frustum (autoBounds), which
  // looks ahead in the recording but does not change what is fused when.
  const io::DatasetSpec spec = io::parseDatasetSpec(o.spec);
  std::unique_ptr<Sequence> seq = io::openDataset(spec);
  if (seq->size() == 0) throwDataError(o.spec, "frames", "the sequence has no frames");
  fusion::FusionParams fp = resolveFusionParams(spec, *seq, o.fusion, g);
  // The replay integrates frame by frame itself; ICP lives in fusion::fuseSequence.
  if (fp.refine_poses != fusion::PoseRefinement::None)
    throwUsageError("--refine-poses", "replay does not refine poses yet (use fuse --refine-poses icp)");
  std::string bounds_source = applyDatasetWorkspace(fp, *seq, o.fusion);
  const auto noise = sensor::resolveNoiseModel(fp.sensor, configDir());
  fp = fusion::withSensorLimits(fp, *noise);  // the sensor's depth range for the bounds and the tracker
  const fusion::Tracking track = parseTrackFlag(o.track, *seq, spec);
  const bool has_poses = fusion::sequenceHasPoses(*seq);
  if (!o.out_poses.empty() && track == fusion::Tracking::None)
    throwUsageError("--out-poses", "needs --track icp (without tracking the poses are the dataset's)");
  std::optional<fusion::FrameTracker> tracker;
  if (track != fusion::Tracking::None)
    tracker.emplace(fusion::TrackerParams{}, has_poses, fp.min_depth_m, fp.max_depth_m);
  if (!fp.bounds) {
    StageTimer::Scope s(&g.timer, "auto_bounds");
    fp.bounds = fusion::autoBounds(*seq, fp);
    bounds_source = "auto";
  }
  if (!box.intersects(*fp.bounds)) throwUsageError("--bbox", "the box does not overlap the fusion bounds");
  std::unique_ptr<fusion::Integrator> integrator = fusion::makeIntegrator(fp, *noise);

  // The policy loop. Frames are read once, in order; `pending` holds the frames that
  // arrived since the last tick (only the newest is kept unless --integrate all).
  const Intrinsics& k = seq->intrinsics();
  const size_t n = seq->size();
  std::vector<DepthFrame> pending;
  size_t next = 0, fused = 0, skipped = 0;
  std::optional<DepthFrame> lookahead;
  auto peek = [&]() -> const DepthFrame& {
    if (!lookahead) {
      StageTimer::Scope s(&g.timer, "load");
      lookahead = seq->frame(next);
    }
    return *lookahead;
  };
  const double t0 = peek().timestamp_s;
  double last_t = t0;
  nlohmann::json steps = nlohmann::json::array();
  nlohmann::json previous_eval;
  std::optional<size_t> first_step;
  double first_time = 0;
  size_t first_frames = 0;
  int last_frame_index = -1;
  double last_frame_time = 0;
  constexpr double kEps = 1e-9;
  for (size_t step = 0; next < n || !pending.empty(); ++step) {
    const double tick = t0 + static_cast<double>(step) / o.rate_hz;
    while (next < n && peek().timestamp_s <= tick + kEps) {
      DepthFrame f = std::move(*lookahead);
      lookahead.reset();
      if (!(f.timestamp_s >= last_t - kEps))
        throwDataError(f.source, "timestamp_s", "timestamps must not decrease (frame " + std::to_string(next) + ")");
      last_t = f.timestamp_s;
      ++next;
      if (!fuse_all && !pending.empty()) {
        ++skipped;
        pending.clear();
      }
      pending.push_back(std::move(f));
    }
    nlohmann::json s;
    s["step"] = step;
    s["time_s"] = tick - t0;
    nlohmann::json integrated = nlohmann::json::array();
    double integrate_ms = 0;
    for (DepthFrame& f : pending) {
      if (tracker) {
        StageTimer::Scope ts(&g.timer, "track");
        const auto pose = tracker->track(integrator->volume(), f, k);
        if (!pose) continue;  // lost: not integrated (fusion/tracking.hpp)
        f.T_W_C = *pose;
      }
      const auto a = std::chrono::steady_clock::now();
      integrator->integrate(f, k);
      integrate_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
      integrated.push_back(f.index);
      last_frame_index = f.index;
      last_frame_time = f.timestamp_s - t0;
      ++fused;
    }
    const bool new_data = !pending.empty();
    pending.clear();
    g.timer.record("integrate", integrate_ms);
    s["frame_index"] = last_frame_index;
    s["frame_time_s"] = last_frame_time;
    s["frames_integrated"] = integrated;
    s["frames_fused"] = fused;
    s["frames_skipped"] = skipped;
    nlohmann::json timing = {
        {"integrate", integrate_ms}, {"contacts", 0.0}, {"pairs", 0.0}, {"poses", 0.0}, {"ik", 0.0}};
    if (new_data) {
      StageTimer st;
      const grasp::GraspResult r = grasp::planGrasps(integrator->volume(), integrator->params(), box, gripper,
                                                     *setup.lut, setup.params, setup.reachability(), &st);
      for (const char* stage : {"contacts", "pairs", "poses", "ik"}) {
        timing[stage] = stageTotal(st, stage);
        g.timer.record(stage, stageTotal(st, stage));
      }
      const bool available = !r.grasps.empty() && r.grasps.front().feasible;
      previous_eval = {{"best_p_fc", r.best_p_fc},
                       {"contacts", r.contacts.kept},
                       {"candidates",
                        {{"pairs", r.pairs},
                         {"pairs_resolved", r.pairs_resolved},
                         {"collision_free", r.collision_free},
                         {"reachable", r.reachability_checked ? nlohmann::json(r.reachable) : nlohmann::json(nullptr)},
                         {"grasps", r.grasps.size()}}},
                       {"grasp_available", available},
                       {"top_grasp", r.grasps.empty() ? nlohmann::json(nullptr) : grasp::toJson(r.grasps.front())}};
      if (available && !first_step) {
        first_step = step;
        first_time = tick - t0;
        first_frames = fused;
      }
    }
    // A tick without a new frame leaves the volume unchanged: the previous evaluation holds.
    s["evaluated"] = new_data;
    for (auto it = previous_eval.begin(); it != previous_eval.end(); ++it) s[it.key()] = it.value();
    s["timing_ms"] = timing;
    steps.push_back(std::move(s));
  }

  nlohmann::json j;
  j["command"] = "replay";
  j["dataset"] = spec.canonical();
  j["bbox_m"] = boxJson(box);
  j["rate_hz"] = o.rate_hz;
  j["integrate"] = o.integrate;
  j["variant"] = fusion::variantName(fp.variant);
  j["fusion_bounds_m"] = boxJson(*fp.bounds);
  j["fusion_bounds_source"] = bounds_source;
  j["evaluator"] = grasp::evaluatorName(setup.params.evaluator);
  j["gripper"] = gripper.name;
  j["robot"] = setup.robot ? nlohmann::json(setup.robot->name) : nlohmann::json(nullptr);
  nlohmann::json params = graspParametersJson(o.grasp, setup);
  params["fusion"] = integrator->params().toJson();
  params["noise_model"] = {{"name", noise->name()}, {"parameters", noise->parameters()}};
  j["parameters"] = params;
  j["steps"] = steps;
  j["track"] = fusion::trackingName(track);
  j["poses_given"] = has_poses;
  if (tracker) {
    nlohmann::json tf = nlohmann::json::array();
    size_t lost = 0;
    for (const auto& f : tracker->frames()) tf.push_back(f.toJson()), lost += f.tracked ? 0 : 1;
    j["tracking"] = {{"frames", tf}, {"lost_frames", lost}, {"reported_poses_refined", has_poses}};
    if (!o.out_poses.empty()) writeFileAtomically(o.out_poses, fusion::tumTrajectory(tracker->frames()));
  }
  j["summary"] = {{"steps", steps.size()},
                  {"sequence_frames", n},
                  {"frames_fused", fused},
                  {"frames_skipped", skipped},
                  {"sequence_duration_s", last_t - t0},
                  {"grasp_available", first_step.has_value()},
                  {"first_grasp_step", first_step ? nlohmann::json(*first_step) : nlohmann::json(nullptr)},
                  {"first_grasp_time_s", first_step ? nlohmann::json(first_time) : nlohmann::json(nullptr)},
                  {"first_grasp_frames_fused", first_step ? nlohmann::json(first_frames) : nlohmann::json(nullptr)},
                  {"final_best_p_fc", previous_eval.value("best_p_fc", 0.0)}};
  emitResult(j, o.out, g);
  if (!o.report.empty()) {
    // `--report DIR`: the timeline, the final reconstruction (unthresholded, the page's
    // slider starting at the extraction threshold) and the camera path of the sequence.
    report::ReportParams rp;
    rp.out_dir = o.report;
    rp.config_dir = configDir();
    rp.title = "probgrasp replay report";
    rp.documents.push_back({o.out.empty() ? "probgrasp replay (this run)" : o.out, j});
    fusion::ExtractionParams ep;
    ep.apply_threshold = false;
    report::ReportCloud cloud;
    cloud.name = "final reconstruction (" + fusion::variantName(fp.variant) + ")";
    for (const auto& pt : integrator->extractSurface(ep)) {
      cloud.points.push_back(pt.position);
      cloud.sigma.push_back(pt.sigma);
    }
    if (fusion::usesSigmaThreshold(fp.variant)) cloud.sigma_threshold = integrator->params().sigma_threshold;
    rp.clouds.push_back(std::move(cloud));
    rp.inputs.push_back(o.spec);
    report::writeReport(rp);
  }
}

void registerReplay(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<ReplayOptions>();
  auto* sub = app.add_subcommand(
      "replay",
      "Replay a sequence at a policy rate, fusing with --variant (default proposed) and planning grasps after each "
      "step");
  sub->add_option("spec", o->spec, "Dataset spec KIND:PATH[?k=v...] (robi:, dir:, bag:, synth:)")->required();
  sub->add_option("--bbox", o->bbox, "Target box x0,y0,z0,x1,y1,z1 in world [m]")->required();
  sub->add_option("--out", o->out, "Write the JSON timeline here (default: stdout)");
  sub->add_option("--rate", o->rate_hz, "Policy rate [Hz of sequence time], in (0, 1000]")
      ->capture_default_str()
      ->check(numberAbove(0, 1000));
  sub->add_option("--integrate", o->integrate,
                  "all: fuse every frame that arrived since the last tick (the thesis: fusion at the sensor rate, "
                  "planning at the policy rate) | latest: fuse only the newest frame at each tick and skip the "
                  "rest (a fusion that cannot keep up with the sensor)")
      ->capture_default_str()
      ->check(CLI::IsMember({"all", "latest"}));
  sub->add_option("--track", o->track,
                  "Camera tracking: none | icp (frame-to-model ICP of each fused frame; refines the dataset's poses "
                  "when it has them). Needs explicit --bounds or a dataset workspace when the poses are unknown")
      ->capture_default_str();
  sub->add_option("--out-poses", o->out_poses,
                  "With --track icp: the tracked trajectory of the fused frames in TUM format (t tx ty tz qx qy qz qw) "
                  "[s, m] [none]");
  sub->add_option("--report", o->report,
                  "Also write an HTML report (probgrasp report) of the timeline, the final reconstruction and the "
                  "camera path into this folder");
  addFusionOptions(sub, o->fusion, true);
  addGraspOptions(sub, o->grasp, " per step");
  sub->callback([o, &g] { setAction([o, &g] { runReplay(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(replay, registerReplay);

}  // namespace probgrasp::cli
