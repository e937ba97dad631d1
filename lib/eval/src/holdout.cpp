// Held-out depth prediction (holdout.hpp): fuse all frames but every K-th, ray-cast the
// held-out views, score against their measured depth.
#include "probgrasp/eval/holdout.hpp"

#include <chrono>
#include <cmath>
#include <mutex>

#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/eval/nearest.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "scene_workers.hpp"
#ifdef PROBGRASP_EVAL_HAS_SYNTH
#include "probgrasp/synth/synth.hpp"
#endif

namespace probgrasp::eval {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The frames of `base` that are not held out, as a sequence of their own (so that
/// fuseSequence, its auto bounds and its pose refinement see only the fused frames).
class FusedFrames : public Sequence {
 public:
  FusedFrames(const Sequence& base, const std::vector<size_t>& held_out) : base_(base) {
    size_t h = 0;
    for (size_t i = 0; i < base.size(); ++i) {
      if (h < held_out.size() && held_out[h] == i) {
        ++h;
        continue;
      }
      index_.push_back(i);
    }
  }
  const SequenceMetadata& metadata() const override { return base_.metadata(); }
  const Intrinsics& intrinsics() const override { return base_.intrinsics(); }
  size_t size() const override { return index_.size(); }
  DepthFrame frame(size_t i) const override { return base_.frame(index_.at(i)); }
  const Scene& scene() const override { return base_.scene(); }

 private:
  const Sequence& base_;
  std::vector<size_t> index_;
};

}  // namespace

nlohmann::json HoldoutParams::toJson() const {
  nlohmann::json vs = nlohmann::json::array();
  for (auto v : variants) vs.push_back(fusion::variantName(v));
  return {{"holdout_every", every_k},
          {"variants", vs},
          {"fusion", fusion},
          {"raycast_step_voxels", raycast_step_voxels},
          {"sigma_calibration", {{"bins", error_sigma.bins}, {"trim_fraction", error_sigma.trim_fraction}}},
          {"held_out_frames", "0-based indices K-1, 2K-1, ... (every K-th frame); all others fused"},
          {"error", "|z_raycast - z_measured| per measured pixel with a hit; median from 1 um bins"},
          {"sigma", "sqrt(1/min(W1, W2)) of the nearest unthresholded surface point, times the truncation [m]"}};
}

std::vector<size_t> heldOutFrames(size_t frames, int every_k) {
  if (every_k < 2) throwUsageError("HoldoutParams::every_k", "must be >= 2 (got " + std::to_string(every_k) + ")");
  if (static_cast<size_t>(every_k) > frames)
    throwUsageError("HoldoutParams::every_k", "K = " + std::to_string(every_k) + " exceeds the " +
                                                  std::to_string(frames) + " frames of the recording");
  std::vector<size_t> out;
  for (size_t i = static_cast<size_t>(every_k) - 1; i < frames; i += static_cast<size_t>(every_k)) out.push_back(i);
  return out;
}

void scoreHeldOutFrame(const DepthImage& measured, const DepthImage& predicted, double min_depth_m, double max_depth_m,
                       HoldoutCounts& counts, std::vector<size_t>* pixels) {
  if (measured.width() != predicted.width() || measured.height() != predicted.height())
    throwUsageError("scoreHeldOutFrame", "measured and predicted images differ in size");
  for (int v = 0; v < measured.height(); ++v)
    for (int u = 0; u < measured.width(); ++u) {
      const double zm = measured(u, v);
      if (!std::isfinite(zm) || zm <= 0 || zm < min_depth_m || zm > max_depth_m) continue;
      ++counts.measured;
      const double zp = predicted(u, v);
      if (!(zp > 0) || !std::isfinite(zp)) continue;
      counts.add(std::abs(zp - zm));
      if (pixels) pixels->push_back(static_cast<size_t>(v) * static_cast<size_t>(measured.width()) + u);
    }
}

HoldoutOutcome evaluateHoldout(const Sequence& seq, const fusion::FusionParams& fp, const HoldoutParams& params,
                               StageTimer* timer) {
  using clock = std::chrono::steady_clock;
  HoldoutOutcome out;
  out.held_out = heldOutFrames(seq.size(), params.every_k);
  const FusedFrames fused(seq, out.held_out);
  const auto noise = sensor::resolveNoiseModel(fp.sensor, params.config_dir);
  fusion::FusionResult fr = fusion::fuseSequence(fused, fp, *noise, timer);
  out.fused_frames = fr.frames_fused;
  const fusion::Integrator& integ = *fr.integrator;
  const fusion::FusionParams& used = integ.params();
  out.fusion_parameters = used.toJson();

  auto t0 = clock::now();
  // Sigma of a hit: that of the nearest unthresholded surface point (one body: extraction).
  const std::vector<fusion::SurfacePoint> surface = integ.extractSurface({false, std::nullopt});
  std::vector<Eigen::Vector3f> positions(surface.size());
  for (size_t i = 0; i < surface.size(); ++i) positions[i] = surface[i].position;
  const PointIndex index(std::move(positions));
  if (timer) timer->record("extract", msSince(t0));

  fusion::RaycastParams rp;
  rp.min_depth_m = used.min_depth_m;
  rp.max_depth_m = used.max_depth_m;
  rp.step_voxels = params.raycast_step_voxels;
  const Intrinsics& k = seq.intrinsics();
  const fusion::TsdfVolume& vol = integ.volume();
  for (const size_t f : out.held_out) {
    const DepthFrame frame = seq.frame(f);
    t0 = clock::now();
    const fusion::RaycastResult r = fusion::raycast(vol, k, frame.T_W_C, rp);
    if (timer) timer->record("raycast", msSince(t0));
    t0 = clock::now();
    std::vector<size_t> pixels;
    const size_t first = out.counts.predicted;
    scoreHeldOutFrame(frame.depth, r.depth, used.min_depth_m, used.max_depth_m, out.counts, &pixels);
    out.abs_errors_m.resize(out.counts.predicted);
    out.sigma_m.resize(out.counts.predicted);
    parallelForChunks(pixels.size(), 4096, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        const int u = static_cast<int>(pixels[i] % static_cast<size_t>(k.width));
        const int v = static_cast<int>(pixels[i] / static_cast<size_t>(k.width));
        const double zp = r.depth(u, v), zm = frame.depth(u, v);
        out.abs_errors_m[first + i] = std::abs(zp - zm);
        const Eigen::Vector3d p_C(zp * (u - k.cx) / k.fx, zp * (v - k.cy) / k.fy, zp);
        const Eigen::Vector3f p_W = (frame.T_W_C * p_C).cast<float>();
        size_t nearest = 0;
        double sigma = std::numeric_limits<double>::infinity();
        if (!index.empty()) {
          index.nearest(p_W, &nearest);
          sigma = double(surface[nearest].sigma) * used.truncation_m;
        }
        out.sigma_m[first + i] = sigma;
      }
    });
    if (timer) timer->record("score", msSince(t0));
  }
  out.calibration = errorVersusSigma(out.abs_errors_m, out.sigma_m, params.error_sigma);
  return out;
}

nlohmann::json runHoldout(const std::vector<EvalScene>& all_scenes, const HoldoutParams& params, StageTimer* timer,
                          const EvalProgress& progress) {
#ifdef PROBGRASP_EVAL_HAS_SYNTH
  synth::registerDatasetKind();  // idempotent: synth: specs open like any other
#endif
  if (all_scenes.empty()) throwUsageError("SPEC", "no scenes to evaluate");
  if (params.every_k < 2) heldOutFrames(0, params.every_k);  // the usage error before any data is read
  const std::vector<EvalScene> scenes = selectShard(all_scenes, params.shard_index, params.shard_count);
  const std::vector<fusion::Variant> variants = params.variants.empty() ? fusion::allVariants() : params.variants;
  std::vector<nlohmann::json> per_scene(scenes.size());
  std::mutex timer_mutex;
  detail::forEachScene(scenes.size(), params.jobs, [&](size_t s) {
    const EvalScene& scene = scenes[s];
    const auto seq = io::openDataset(scene.spec);
    if (seq->size() == 0) throwDataError(scene.spec, "frames", "the recording has no frames");
    heldOutFrames(seq->size(), params.every_k);  // K > frames: a usage error before fusing
    const SequenceMetadata& meta = seq->metadata();
    const std::string name = !scene.name.empty() ? scene.name : (!meta.name.empty() ? meta.name : scene.spec);
    std::string category = !scene.category.empty() ? scene.category : meta.category;
    if (category.empty()) category = "unknown";
    std::string bin = scene.bin;
    if (bin.empty() && meta.extra.count("fill")) bin = meta.extra.at("fill");
    if (bin.empty()) bin = detail::specParam(scene.spec, "fill");
    nlohmann::json results = nlohmann::json::array(), fusion_by_variant = nlohmann::json::object();
    for (const auto variant : variants) {
      fusion::FusionParams fp;
      if (!meta.sensor.empty()) fp.sensor = meta.sensor;
      fusion::applyFusionConfig(fp, scene.fusion, name + ": fusion");
      fusion::applyFusionConfig(fp, params.fusion, "eval fusion parameters");
      fp.variant = variant;
      const std::string vname = fusion::variantName(variant);
      spdlog::info("eval --holdout: {} / {}: {} frames, every {}-th held out", name, vname, seq->size(),
                   params.every_k);
      StageTimer local;
      const HoldoutOutcome o = evaluateHoldout(*seq, fp, params, &local);
      nlohmann::json r = toJson(o.counts);
      r["scene"] = name;
      r["spec"] = scene.spec;
      r["category"] = category;
      r["bin"] = bin;
      r["variant"] = vname;
      r["held_out_frames"] = o.held_out;
      r["fused_frames"] = o.fused_frames;
      nlohmann::json bins = nlohmann::json::array();
      for (const auto& b : o.calibration) bins.push_back(toJson(b));
      r["sigma_calibration"] = bins;
      r["sigma_unit"] = "m";
      r["fusion_parameters"] = o.fusion_parameters;
      if (params.timing) r["timing"] = local.toJson();
      fusion_by_variant[vname] = o.fusion_parameters;
      results.push_back(std::move(r));
      if (timer) {
        std::lock_guard<std::mutex> lock(timer_mutex);
        timer->merge(local);
      }
      if (progress) progress();
    }
    per_scene[s] = {
        {"results", results},
        {"scene",
         {{"name", name}, {"spec", scene.spec}, {"category", category}, {"bin", bin}, {"fusion", fusion_by_variant}}}};
  });
  nlohmann::json results = nlohmann::json::array(), scene_list = nlohmann::json::array();
  for (auto& s : per_scene) {
    for (auto& r : s.at("results")) results.push_back(std::move(r));
    scene_list.push_back(std::move(s.at("scene")));
  }
  return {{"kind", kHoldoutResultsKind},
          {"results", results},
          {"scenes", scene_list},
          {"parameters", params.toJson()},
          {"shard", std::to_string(params.shard_index) + "/" + std::to_string(params.shard_count)}};
}

}  // namespace probgrasp::eval
