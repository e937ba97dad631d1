// `probgrasp eval [SPEC|LIST.yaml...]`: the evaluation of thesis 3.3.1 (Tables 4-5, Fig 28)
// over datasets; with no SPEC the embedded synth:bin scenes (the README's main job).
// Output: without --out / --json, Tables 4 and 5 in Markdown on stdout; --json prints the
// results JSON on stdout instead; --out writes it to a file (stdout then stays quiet
// unless --print-tables).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli_common.hpp"
#include "cmd_eval_holdout.hpp"
#include "fuse_options.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/output_set.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/eval/pipeline.hpp"
#include "probgrasp/eval/table.hpp"
#include "probgrasp/report/report.hpp"

namespace probgrasp::cli {
namespace {
struct EvalArgs {
  std::vector<std::string> specs;
  std::string variants = "all";
  std::string out;
  bool json = false;
  bool print_tables = false;
  int jobs = 1;
  std::string shard = "1/1";
  std::string export_ply;
  std::string robi_root;
  double voxel_size_m = 0, truncation_m = 0;
  std::string sensor;
  double inlier_threshold_m = 0, object_distance_m = 0, tt_voxel_m = -1;
  std::string aggregate = "pooled";
  std::string refine_poses;
  std::string report;
  int holdout = 0;                      ///< --holdout K (0 = not given)
  std::string pixel_mask, depth_range;  // issue 18 parts 4-5
};

/// `--report DIR`: the results, and of --export-ply the clouds of one scene (the first in
/// file-name order) for the first two variants of the run: unthresholded with sigma and
/// error, and the ground truth. (All 42 pairs of the main job would make a report of
/// hundreds of MB; `probgrasp report` takes any other PLY of the folder.)
void writeEvalReport(const EvalArgs& a, const nlohmann::json& result) {
  report::ReportParams rp;
  rp.out_dir = a.report;
  rp.config_dir = configDir();
  rp.title = "probgrasp eval report";
  rp.documents.push_back({a.out.empty() ? "probgrasp eval (this run)" : a.out, result});
  std::vector<std::string> variants;
  for (const auto& r : result.at("results")) {
    const std::string v = r.value("variant", "");
    if (std::find(variants.begin(), variants.end(), v) == variants.end() && variants.size() < 2) variants.push_back(v);
  }
  if (!a.export_ply.empty()) {
    // File names are <scene>_<variant>_sigma_unthresholded.ply and <scene>_<variant>_gt.ply.
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(a.export_ply))
      names.push_back(e.path().filename().string());
    std::string scene;
    const auto prefixOf = [](const std::string& name, const std::string& suffix) -> std::optional<std::string> {
      if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        return std::nullopt;
      return name.substr(0, name.size() - suffix.size());
    };
    for (const auto& n : names)
      for (const auto& v : variants)
        if (auto p = prefixOf(n, "_" + v + "_sigma_unthresholded.ply"); p && (scene.empty() || *p < scene)) scene = *p;
    if (!scene.empty())
      for (const auto& v : variants)
        for (const char* kind : {"_sigma_unthresholded.ply", "_gt.ply"}) {
          const auto f = std::filesystem::path(a.export_ply) / (scene + "_" + v + kind);
          if (std::filesystem::exists(f)) rp.inputs.push_back(f.string());
        }
  }
  report::writeReport(rp);
}

std::vector<fusion::Variant> parseVariants(const std::string& text) {
  if (text == "all") return fusion::allVariants();
  std::vector<fusion::Variant> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) v.push_back(fusion::parseVariant(item));
  if (v.empty()) throwUsageError("--variants", "empty list");
  return v;
}

void registerEval(CLI::App& app, GlobalOptions& g) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Fuse noisy and ground-truth recordings per variant and score them as in thesis 3.3.1 (Tables 4-5, Fig 28). "
      "Without SPEC: the 6 embedded synth:bin scenes (generated once, cached). Output: without --out/--json the two "
      "tables (Markdown) on stdout; --json: the results JSON on stdout; --out FILE: the results JSON in FILE "
      "(stdout quiet unless --print-tables). Table 4 scores the thresholded cloud; Table 5's ME and WE are the "
      "unthresholded mean error and 1/sigma-weighted error (3.3.1). Table layout: see `probgrasp table --help`.");
  sub->add_option("specs", a->specs,
                  "Dataset specs of the NOISY recordings (the ground truth is the same spec with gt=1), or scene "
                  "list files (*.yaml, e.g. eval/robi.yaml). Default: the standard synth:bin scenes");
  sub->add_option(
         "--variants", a->variants,
         "all, or a comma list of proposed, sensor-model, bylow-exp, bylow-lin, bylow-const, traditional, open3d")
      ->capture_default_str();
  sub->add_option("--out", a->out, "Write the results JSON to this file (atomically)");
  sub->add_flag("--json", a->json, "Print the results JSON on stdout instead of the tables");
  sub->add_flag("--print-tables", a->print_tables, "With --out: also print the tables on stdout");
  sub->add_option("--jobs", a->jobs,
                  "Scenes evaluated in parallel, in [1, 1024] (each fuses its variants one after another)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  sub->add_option(
         "--shard", a->shard,
         "Evaluate only shard i of n (scenes k with k mod n = i-1, in list order); merge with `probgrasp table`")
      ->capture_default_str();
  sub->add_option("--export-ply", a->export_ply,
                  "Write per scene and variant: *_error.ply (thresholded, coloured by error, >= 2 mm dark red), "
                  "*_sigma_unthresholded.ply (coloured by sigma), *_gt.ply into this folder");
  sub->add_option("--robi-root", a->robi_root, "ROBI dataset root for scene lists (overrides the list's `root`)");
  sub->add_option("--voxel-size", a->voxel_size_m,
                  "Voxel edge [m], in (0, 1], for every scene (default: the scene list's / dataset's; FusionParams "
                  "0.0005)")
      ->check(numberAbove(0, 1));
  sub->add_option("--truncation", a->truncation_m,
                  "Truncation distance xi [m], in (0, 1] (default: the scene list's; FusionParams 0.0015)")
      ->check(numberAbove(0, 1));
  sub->add_option(
      "--sensor", a->sensor,
      "Noise model for proposed / sensor-model (d435|ensenso|kinect|constant|FILE.yaml; default: the dataset's)");
  sub->add_option("--inlier-threshold", a->inlier_threshold_m,
                  "Inlier distance [m], in (0, 1] (default 0.002, Table 3)")
      ->check(numberAbove(0, 1));
  sub->add_option("--object-distance", a->object_distance_m,
                  "Object mask distance [m], in (0, 1] (default 0.01, Table 3)")
      ->check(numberAbove(0, 1));
  sub->add_option("--tt-voxel", a->tt_voxel_m,
                  "Common spacing [m], in (0, 1], for the Tanks-and-Temples scores (default: 2 x voxel size)")
      ->check(numberAbove(0, 1));
  sub->add_option("--refine-poses", a->refine_poses,
                  "none | icp: ICP pose refinement of the noisy recordings (thesis 2.2.4; the ground truth is never "
                  "refined) (default: config, none)")
      ->check(CLI::IsMember({"none", "icp"}));
  sub->add_option("--pixel-mask", a->pixel_mask,
                  "own | common: own (the default: the thesis's protocol) lets each variant cut its own pixels (the "
                  "sensor-model variants also drop pixels without a normal or beyond the max incidence, and those get "
                  "no free-space marking); common gives every variant that union, so all fuse the same pixels. The "
                  "results carry the pixel counts per variant and reason (fusion_parameters.pixel_counts)")
      ->check(CLI::IsMember({"own", "common"}));
  sub->add_option("--depth-range", a->depth_range,
                  "MIN,MAX [m]: the depths fused, 0 <= MIN < MAX (default: the scene list's, else the sensor's range "
                  "from configs/sensors, else 0.05-3 m)");
  sub->add_option("--aggregate", a->aggregate, "How printed tables combine scenes: pooled | scene-mean")
      ->check(CLI::IsMember({"pooled", "scene-mean"}))
      ->capture_default_str();
  sub->add_option("--report", a->report,
                  "Also write an HTML report (probgrasp report) into this folder: the results and, with --export-ply, "
                  "the clouds of the first scene for the first two variants");
  CLI::Option* holdout_opt = sub->add_option(
      "--holdout", a->holdout,
      "Evaluate WITHOUT ground truth: fuse every frame but every K-th (K >= 2, <= frames; frames "
      "K-1, 2K-1, ... 0-based are held out), ray-cast the held-out views and score against their "
      "measured depth (median / mean |depth error| mm, coverage % of measured pixels, sigma "
      "calibration); any dataset kind. Results kind probgrasp-eval-holdout-results; tables: "
      "`probgrasp table R.json --kind holdout|holdout-calibration` [frames; default: off, the 3.3.1 evaluation]");
  sub->callback([a, &g, holdout_opt] {
    setAction([a, &g, holdout_opt] {
      const bool holdout = holdout_opt->count() > 0;
      if (holdout)
        for (const auto& [flag, given] : {std::pair<const char*, bool>{"--export-ply", !a->export_ply.empty()},
                                          {"--report", !a->report.empty()},
                                          {"--inlier-threshold", a->inlier_threshold_m > 0},
                                          {"--object-distance", a->object_distance_m > 0},
                                          {"--tt-voxel", a->tt_voxel_m >= 0}})
          if (given) throwUsageError(flag, "needs ground truth: not available with --holdout");
      eval::EvalParams p;
      p.variants = parseVariants(a->variants);
      p.jobs = a->jobs;
      eval::parseShard(a->shard, p.shard_index, p.shard_count);
      p.export_ply_dir = a->export_ply;
      p.config_dir = configDir();
      p.timing = g.timing;
      if (auto c = configValue(g, "eval.fusion")) p.fusion = yamlToJson(*c);
      if (auto c = configValue(g, "eval.inlier_threshold_m")) p.inlier_threshold_m = c->as<double>();
      if (auto c = configValue(g, "eval.object_distance_m")) p.object_distance_m = c->as<double>();

      std::vector<eval::EvalScene> scenes;
      const auto useList = [&](const eval::SceneList& l) {
        if (l.inlier_threshold_m) p.inlier_threshold_m = *l.inlier_threshold_m;
        if (l.object_distance_m) p.object_distance_m = *l.object_distance_m;
        scenes.insert(scenes.end(), l.scenes.begin(), l.scenes.end());
      };
      if (a->specs.empty()) {
        useList(eval::standardScenes(configDir()));
      } else {
        for (const auto& s : a->specs) {
          const bool list = s.size() > 5 && (s.rfind(".yaml") == s.size() - 5 || s.rfind(".yml") == s.size() - 4);
          if (list) {
            useList(eval::loadSceneList(s, a->robi_root));
          } else {
            eval::EvalScene e;
            e.spec = s;
            scenes.push_back(e);
          }
        }
      }
      if (a->voxel_size_m > 0) p.fusion["voxel_size_m"] = a->voxel_size_m;
      if (a->truncation_m > 0) p.fusion["truncation_m"] = a->truncation_m;
      if (!a->sensor.empty()) p.fusion["sensor"] = a->sensor;
      if (!a->refine_poses.empty()) p.fusion["refine_poses"] = a->refine_poses;
      if (!a->pixel_mask.empty()) p.fusion["pixel_mask"] = a->pixel_mask;
      if (!a->depth_range.empty()) {
        const auto [lo, hi] = parseDepthRange(a->depth_range);
        p.fusion["min_depth_m"] = lo;
        p.fusion["max_depth_m"] = hi;
      }
      if (a->inlier_threshold_m > 0) p.inlier_threshold_m = a->inlier_threshold_m;
      if (a->object_distance_m > 0) p.object_distance_m = a->object_distance_m;
      if (a->tt_voxel_m >= 0) p.tt_voxel_m = a->tt_voxel_m;
      if (!(p.inlier_threshold_m > 0)) throwUsageError("--inlier-threshold", "must be > 0");
      if (!(p.object_distance_m > 0)) throwUsageError("--object-distance", "must be > 0");
      if (holdout) {
        runEvalHoldout({a->holdout, scenes, &p, a->out, a->json, a->print_tables}, g);
        return;
      }

      const size_t units = eval::selectShard(scenes, p.shard_index, p.shard_count).size() * p.variants.size();
      Progress progress("eval", units);
      nlohmann::json result = eval::runEvaluation(scenes, p, &g.timer, [&progress] { progress.advance(); });
      progress.finish();

      const bool tables = a->out.empty() ? !a->json : a->print_tables;
      {
        OutputSet outputs;  // the results file and the report folder appear together or not at all
        if (!a->out.empty()) emitResult(result, a->out, g);
        if (!a->report.empty()) writeEvalReport(*a, result);
        outputs.commit();
      }
      if (a->json && a->out.empty()) emitResult(result, "", g);
      if (tables) {
        // Rendered from the JSON round trip so that `probgrasp table R.json` prints the same bytes.
        const auto rs = eval::resultsFromJson(nlohmann::json::parse(result.dump()), "results");
        eval::TableOptions o;
        o.aggregation = eval::parseAggregation(a->aggregate);
        o.kind = eval::TableKind::Reconstruction;
        std::cout << "## Reconstruction (Table 4 layout)\n\n" << eval::renderTable(rs, o) << "\n";
        o.kind = eval::TableKind::Uncertainty;
        std::cout << "## Uncertainty (Table 5 layout)\n\n" << eval::renderTable(rs, o) << std::flush;
      }
    });
  });
}
}  // namespace
PROBGRASP_REGISTER_COMMAND(eval, registerEval);
}  // namespace probgrasp::cli
