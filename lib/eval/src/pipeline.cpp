// The 3.3.1 protocol over datasets: fuse noisy and GT recordings per variant, mask to
// 1 cm around the GT objects, score (see pipeline.hpp).
#include "probgrasp/eval/pipeline.hpp"
#include "probgrasp/fusion/threshold_equivalent.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/nearest.hpp"
#include "probgrasp/eval/object_mask.hpp"
#include "probgrasp/eval/ply_export.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "scene_workers.hpp"
#ifdef PROBGRASP_EVAL_HAS_SYNTH
#include "probgrasp/synth/synth.hpp"
#endif

namespace fs = std::filesystem;

namespace probgrasp::eval {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Cloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<double> sigma;
};

// Keeps the surface points within `max_d` of an object (3.3.1).
Cloud maskedCloud(const std::vector<fusion::SurfacePoint>& sp, const ObjectMask& mask, double max_d) {
  std::vector<Eigen::Vector3f> pos(sp.size());
  for (size_t i = 0; i < sp.size(); ++i) pos[i] = sp[i].position;
  Cloud c;
  for (size_t i : mask.select(pos, max_d)) {
    c.points.push_back(sp[i].position);
    c.normals.push_back(sp[i].normal);
    c.sigma.push_back(static_cast<double>(sp[i].sigma));
  }
  return c;
}

std::unique_ptr<fusion::Integrator> fuse(const Sequence& seq, const fusion::FusionParams& fp,
                                         const sensor::NoiseModel& noise) {
  if (fp.refine_poses != fusion::PoseRefinement::None) {
    // ICP pose refinement (thesis 2.2.4) runs inside fuseSequence.
    fusion::FusionResult r = fusion::fuseSequence(seq, fp, noise);
    double max_t = 0, max_r = 0;
    size_t refined = 0;
    for (const auto& c : r.pose_corrections) {
      max_t = std::max(max_t, c.translation_m);
      max_r = std::max(max_r, c.rotation_rad);
      refined += c.refined ? 1 : 0;
    }
    spdlog::info("eval: {}: pose refinement {} refined {} of {} frames, largest correction {:.3f} mm, {:.4f} deg",
                 seq.metadata().spec, fusion::poseRefinementName(fp.refine_poses), refined, r.pose_corrections.size(),
                 max_t * 1e3, max_r * 180 / M_PI);
    return std::move(r.integrator);
  }
  auto integrator = fusion::makeIntegrator(fp, noise);
  const Intrinsics& k = seq.intrinsics();
  for (size_t i = 0; i < seq.size(); ++i) integrator->integrate(seq.frame(i), k);
  return integrator;
}

std::string sanitize(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s;
}

using detail::specParam;

}  // namespace

nlohmann::json EvalParams::toJson() const {
  nlohmann::json vs = nlohmann::json::array();
  for (auto v : variants) vs.push_back(fusion::variantName(v));
  return {{"variants", vs},
          {"fusion", fusion},
          {"inlier_threshold_m", inlier_threshold_m},
          {"object_distance_m", object_distance_m},
          {"tt_thresholds_m", tt_thresholds_m},
          {"tt_voxel_m", tt_voxel_m},
          {"error_vs_sigma", {{"bins", error_sigma.bins}, {"trim_fraction", error_sigma.trim_fraction}}},
          {"me_we",
           "apply_threshold=false (sigma_thr = inf, W_thr = 0) for the reconstruction and the GT "
           "reconstruction; error = distance to the nearest point of the unthresholded GT reconstruction; "
           "sigma_p^2 = 1/min(W1, W2)"}};
}

void parseShard(const std::string& text, int& index, int& count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    size_t u1 = 0, u2 = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    index = std::stoi(a, &u1);
    count = std::stoi(b, &u2);
    if (u1 != a.size() || u2 != b.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throwUsageError("shard", "'" + text + "' is not of the form i/n");
  }
  if (count < 1 || index < 1 || index > count) throwUsageError("shard", "'" + text + "': need 1 <= i <= n");
}

std::vector<EvalScene> selectShard(const std::vector<EvalScene>& scenes, int index, int count) {
  if (count < 1 || index < 1 || index > count) throwUsageError("shard", "need 1 <= i <= n");
  std::vector<EvalScene> out;
  for (size_t k = 0; k < scenes.size(); ++k)
    if (static_cast<int>(k % static_cast<size_t>(count)) == index - 1) out.push_back(scenes[k]);
  return out;
}

std::string groundTruthSpec(const std::string& spec) {
  io::DatasetSpec s = io::parseDatasetSpec(spec);
  if (s.getBool("gt", false))
    throwUsageError(spec, "already selects the ground-truth recording (gt=1); give the noisy recording");
  s.params["gt"] = "1";
  return s.canonical();
}

SceneList standardScenes(const std::string& config_dir) {
#ifdef PROBGRASP_EVAL_HAS_SYNTH
  const fs::path cfg = fs::path(config_dir) / "eval" / "synth_bin.yaml";
  SceneList listed;
  if (!config_dir.empty() && fs::exists(cfg)) listed = loadSceneList(cfg.string());
  SceneList out = listed;
  out.scenes.clear();
  for (const auto& spec : synth::standardBinScenes()) {
    EvalScene s;
    s.spec = spec;
    const std::string fill = specParam(spec, "fill"), material = specParam(spec, "material");
    s.name = "synth-" + (fill.empty() ? std::string("bin") : fill) + "-" +
             (material.empty() ? std::string("default") : material);
    s.bin = fill;
    s.category = material;
    s.fusion = listed.fusion;  // the file's shared fusion settings
    out.scenes.push_back(s);
  }
  return out;
#else
  (void)config_dir;
  throw UsageError("this build has no lib/synth: give dataset specs to evaluate");
#endif
}

std::vector<SceneVariantResult> evaluateScene(const EvalScene& scene, const EvalParams& params, StageTimer* timer,
                                              const EvalProgress& progress) {
  using clock = std::chrono::steady_clock;
#ifdef PROBGRASP_EVAL_HAS_SYNTH
  synth::registerDatasetKind();  // idempotent: synth: specs open like any other
#endif
  const std::string gt_spec = scene.gt_spec.empty() ? groundTruthSpec(scene.spec) : scene.gt_spec;
  auto t0 = clock::now();
  const auto noisy = io::openDataset(scene.spec);
  std::unique_ptr<Sequence> gt;
  try {
    gt = io::openDataset(gt_spec);
  } catch (const DataError& e) {
    throwDataError(gt_spec, "ground truth", std::string("cannot open the ground-truth recording: ") + e.what());
  }
  if (timer) timer->record("open", msSince(t0));
  if (noisy->size() == 0) throwDataError(scene.spec, "frames", "the recording has no frames");
  if (gt->size() == 0) throwDataError(gt_spec, "frames", "the ground-truth recording has no frames");
  const Scene& objects = gt->scene().objects.empty() ? noisy->scene() : gt->scene();
  const ObjectMask mask = ObjectMask::fromScene(objects, gt_spec);

  const SequenceMetadata& meta = noisy->metadata();
  const std::string name = !scene.name.empty() ? scene.name : (!meta.name.empty() ? meta.name : scene.spec);
  std::string category = !scene.category.empty() ? scene.category : meta.category;
  if (category.empty()) category = "unknown";
  std::string bin = scene.bin;
  if (bin.empty() && meta.extra.count("fill")) bin = meta.extra.at("fill");
  if (bin.empty()) bin = specParam(scene.spec, "fill");

  // The objects' box grown so that every voxel that can yield a point within the object
  // distance is inside (see pipeline.hpp).
  Eigen::AlignedBox3d object_box;
  for (const auto& o : objects.objects)
    if (auto b = o.worldBounds()) object_box.extend(*b);

  const std::vector<fusion::Variant> variants = params.variants.empty() ? fusion::allVariants() : params.variants;
  std::vector<SceneVariantResult> out;
  for (const auto variant : variants) {
    StageTimer local;
    fusion::FusionParams fp;
    if (!meta.sensor.empty()) fp.sensor = meta.sensor;
    fusion::applyFusionConfig(fp, scene.fusion, name + ": fusion");
    fusion::applyFusionConfig(fp, params.fusion, "eval fusion parameters");
    fp.variant = variant;
    if (!fp.bounds) {
      const double margin = params.object_distance_m + fp.truncation_m + 2 * fp.voxel_size_m;
      fp.bounds = Eigen::AlignedBox3d(object_box.min().array() - margin, object_box.max().array() + margin);
    }
    const auto noise = sensor::resolveNoiseModel(fp.sensor, params.config_dir);
    const std::string vname = fusion::variantName(variant);
    spdlog::info("eval: {} / {}: fusing {} noisy and {} ground-truth frames", name, vname, noisy->size(), gt->size());

    t0 = clock::now();
    std::vector<fusion::SurfacePoint> rec_thr, rec_all;
    nlohmann::json fusion_json;
    {
      auto integ = fuse(*noisy, fp, *noise);
      local.record("fuse_noisy", msSince(t0));
      t0 = clock::now();
      rec_thr = integ->extractSurface({true, std::nullopt});
      rec_all = integ->extractSurface({false, std::nullopt});
      fusion_json = integ->params().toJson();
      fusion_json["extraction_threshold"] = fusion::thresholdEquivalent(integ->params(), *noise).toJson();
      fusion_json["pixel_counts"] = integ->pixelCounts().toJson();  // noisy recording, per reason
      local.record("extract", msSince(t0));
    }
    t0 = clock::now();
    std::vector<fusion::SurfacePoint> gt_thr, gt_all;
    nlohmann::json gt_pixels;
    {
      // The ground-truth recording has exact poses: never refined.
      fusion::FusionParams fp_gt = fp;
      fp_gt.refine_poses = fusion::PoseRefinement::None;
      auto integ = fuse(*gt, fp_gt, *noise);
      local.record("fuse_gt", msSince(t0));
      t0 = clock::now();
      gt_thr = integ->extractSurface({true, std::nullopt});
      gt_all = integ->extractSurface({false, std::nullopt});
      gt_pixels = integ->pixelCounts().toJson();
      local.record("extract", msSince(t0));
    }
    t0 = clock::now();
    const Cloud s_hat = maskedCloud(rec_thr, mask, params.object_distance_m);
    const Cloud s_all = maskedCloud(rec_all, mask, params.object_distance_m);
    const Cloud s_gt = maskedCloud(gt_thr, mask, params.object_distance_m);
    const Cloud s_gt_all = maskedCloud(gt_all, mask, params.object_distance_m);
    local.record("mask", msSince(t0));
    if (s_gt.points.empty())
      throwDataError(gt_spec, vname,
                     "the ground-truth reconstruction has no points within " +
                         std::to_string(params.object_distance_m * 1e3) + " mm of the objects");

    t0 = clock::now();
    SceneVariantResult r;
    r.scene = name;
    r.spec = scene.spec;
    r.gt_spec = gt_spec;
    r.category = category;
    r.bin = bin;
    r.variant = vname;
    r.reconstruction = reconstructionMetrics(s_hat.points, s_gt.points, params.inlier_threshold_m);
    const PointIndex gt_index(s_gt.points);
    // ME / WE: the unthresholded reconstruction against the unthresholded ground truth.
    // Against the thresholded S, the reference would differ per variant (each variant's
    // own threshold thins its S: proposed's sigma rule keeps far fewer noise-free points
    // seen rarely or at grazing incidence than W >= 3 does), and a noisy point in a gap
    // of S measures its distance to the next surface: the variant with the strictest
    // threshold then has the largest ME, whatever its fusion does (datasets/../eval README).
    const PointIndex gt_all_index(s_gt_all.points);
    const std::vector<double> err = nearestDistances(s_all.points, gt_all_index);
    r.uncertainty = uncertaintyMetrics(err, s_all.sigma);
    r.error_vs_sigma = errorVersusSigma(err, s_all.sigma, params.error_sigma);
    r.n_points_unthresholded = s_all.points.size();
    r.tt_voxel_m = params.tt_voxel_m > 0 ? params.tt_voxel_m : 2 * fp.voxel_size_m;
    r.tanks_and_temples = tanksAndTemples(s_hat.points, s_gt.points, params.tt_thresholds_m, r.tt_voxel_m);
    local.record("metrics", msSince(t0));

    if (!params.export_ply_dir.empty()) {
      const fs::path dir = params.export_ply_dir;
      fs::create_directories(dir);
      const std::string stem = sanitize(name) + "_" + vname;
      const std::vector<double> err_thr = nearestDistances(s_hat.points, gt_index);
      writeColouredPly(dir / (stem + "_error.ply"), {s_hat.points, s_hat.normals, s_hat.sigma, err_thr},
                       ColourBy::Error, params.inlier_threshold_m);
      writeColouredPly(dir / (stem + "_sigma_unthresholded.ply"), {s_all.points, s_all.normals, s_all.sigma, err},
                       ColourBy::Sigma);
      writeColouredPly(dir / (stem + "_gt.ply"),
                       {s_gt.points, s_gt.normals, s_gt.sigma, std::vector<double>(s_gt.points.size(), 0.0)},
                       ColourBy::Sigma);
      writeColouredPly(
          dir / (stem + "_gt_unthresholded.ply"),
          {s_gt_all.points, s_gt_all.normals, s_gt_all.sigma, std::vector<double>(s_gt_all.points.size(), 0.0)},
          ColourBy::Sigma);
    }
    if (params.timing) r.timing = local.toJson();
    r.fusion_parameters = fusion_json;
    r.fusion_parameters["pixel_counts_gt"] = gt_pixels;
    if (timer) timer->merge(local);
    out.push_back(std::move(r));
    if (progress) progress();
  }
  return out;
}

nlohmann::json runEvaluation(const std::vector<EvalScene>& all_scenes, const EvalParams& params, StageTimer* timer,
                             const EvalProgress& progress) {
  if (all_scenes.empty()) throwUsageError("SPEC", "no scenes to evaluate");
  const std::vector<EvalScene> scenes = selectShard(all_scenes, params.shard_index, params.shard_count);
  std::vector<std::vector<SceneVariantResult>> per_scene(scenes.size());
  std::mutex timer_mutex;
  detail::forEachScene(scenes.size(), params.jobs, [&](size_t i) {
    StageTimer t;
    per_scene[i] = evaluateScene(scenes[i], params, timer ? &t : nullptr, progress);
    if (timer) {
      std::lock_guard<std::mutex> lock(timer_mutex);
      timer->merge(t);
    }
  });

  nlohmann::json results = nlohmann::json::array();
  nlohmann::json scene_list = nlohmann::json::array();
  for (size_t i = 0; i < scenes.size(); ++i) {
    nlohmann::json fusion_by_variant = nlohmann::json::object();
    for (const auto& r : per_scene[i]) {
      results.push_back(toJson(r));
      fusion_by_variant[r.variant] = r.fusion_parameters;
    }
    const auto& first = per_scene[i].empty() ? SceneVariantResult{} : per_scene[i].front();
    scene_list.push_back({{"name", first.scene},
                          {"spec", scenes[i].spec},
                          {"gt_spec", first.gt_spec},
                          {"category", first.category},
                          {"bin", first.bin},
                          {"fusion", fusion_by_variant}});
  }
  return {{"kind", "probgrasp-eval-results"},
          {"results", results},
          {"scenes", scene_list},
          {"parameters", params.toJson()},
          {"shard", std::to_string(params.shard_index) + "/" + std::to_string(params.shard_count)}};
}

std::vector<SceneVariantResult> resultsFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("results") || !j.at("results").is_array())
    throwDataError(source, "results", "missing: not a `probgrasp eval` results file");
  std::vector<SceneVariantResult> out;
  for (const auto& e : j.at("results")) out.push_back(resultFromJson(e, source));
  return out;
}

}  // namespace probgrasp::eval
