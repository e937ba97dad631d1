// `probgrasp table R.json... --kind reconstruction|uncertainty|sim|reliability --format md|csv|latex`:
// Tables 4 and 5 (thesis 3.3.1) from one or more `probgrasp eval` results files (shards
// are merged). The layout and aggregation are documented in lib/eval/include/probgrasp/eval/table.hpp.
#include <iostream>

#include "cli_common.hpp"
#include "probgrasp/eval/holdout_table.hpp"
#include "probgrasp/eval/reliability.hpp"
#include "probgrasp/eval/results.hpp"
#include "probgrasp/eval/sim_table.hpp"
#include "probgrasp/eval/table.hpp"

namespace probgrasp::cli {
namespace {
struct TableArgs {
  std::vector<std::string> files;
  std::string kind = "reconstruction";
  std::string format = "md";
  std::string aggregate = "pooled";
};

void registerTable(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<TableArgs>();
  CLI::App* sub =
      app.add_subcommand("table", "Print Table 4 (reconstruction) or Table 5 (uncertainty) from eval results");
  sub->add_option("results", args->files,
                  "Results JSON files written by `probgrasp eval --out` (shards are merged), or `sim --out` JSONL with "
                  "--kind sim or reliability")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option(
         "--kind", args->kind,
         "reconstruction = Table 4 (point distance mm, outliers %, completeness %, F-score % per bin x "
         "category and Total); uncertainty = Table 5 (ME mm, WE mm, WE/ME per variant; ME and WE are the mean and the "
         "1/sigma-weighted mean of the point errors over the UNTHRESHOLDED noisy cloud, 3.3.1); sim = Table 10 from "
         "`probgrasp sim` trial lines (SR, FR, AR, ST, D with 95 % "
         "intervals per setup and policy); reliability = is P_fc a probability: the reliability diagram (10 bins of "
         "the forecast, n, mean forecast, observed success rate with Wilson 95 % interval) and the Brier score "
         "with its decomposition per setup and evaluator over the executed grasps of `probgrasp sim` lines "
         "(heuristic scores rank-normalised, see lib/eval/include/probgrasp/eval/reliability.hpp); holdout = the "
         "held-out "
         "depth prediction of `eval --holdout K` (median and mean |depth error| mm, coverage % per scene and Total); "
         "holdout-calibration = its sigma-calibration curve (|error| quantiles per bin of predicted sigma)")
      ->check(CLI::IsMember({"reconstruction", "uncertainty", "sim", "reliability", "holdout", "holdout-calibration"}))
      ->capture_default_str();
  sub->add_option("--format", args->format, "Output format: md (Markdown), csv, latex")
      ->check(CLI::IsMember({"md", "csv", "latex"}))
      ->capture_default_str();
  sub->add_option("--aggregate", args->aggregate,
                  "How rows and Total combine scenes: pooled (sum the raw counts, then compute the metric; "
                  "bigger scenes weigh more) or scene-mean (unweighted mean of per-scene values)")
      ->check(CLI::IsMember({"pooled", "scene-mean"}))
      ->capture_default_str();
  sub->callback([args, &g] {
    setAction([args, &g] {
      (void)g;
      if (args->kind == "sim" || args->kind == "reliability") {
        std::vector<nlohmann::json> trials;
        for (const auto& f : args->files)
          for (auto& t : eval::readJsonLines(f)) trials.push_back(std::move(t));
        const eval::TableFormat format = eval::parseTableFormat(args->format);
        std::cout << (args->kind == "sim" ? eval::renderSimTable(trials, format)
                                          : eval::renderReliabilityTable(trials, format))
                  << std::flush;
        return;
      }
      if (args->kind == "holdout" || args->kind == "holdout-calibration") {
        std::vector<nlohmann::json> docs;
        for (const auto& f : args->files) docs.push_back(eval::loadHoldoutResults(f));
        const eval::TableFormat format = eval::parseTableFormat(args->format);
        std::cout << (args->kind == "holdout" ? eval::renderHoldoutTable(docs, args->files, format)
                                              : eval::renderHoldoutCalibrationTable(docs, args->files, format))
                  << std::flush;
        return;
      }
      std::vector<std::vector<eval::SceneVariantResult>> parts;
      for (const auto& f : args->files) parts.push_back(eval::loadResults(f));
      const auto merged = eval::mergeResults(parts, args->files);
      eval::TableOptions o;
      o.kind = eval::parseTableKind(args->kind);
      o.format = eval::parseTableFormat(args->format);
      o.aggregation = eval::parseAggregation(args->aggregate);
      std::cout << eval::renderTable(merged, o) << std::flush;
    });
  });
}
}  // namespace
PROBGRASP_REGISTER_COMMAND(table, registerTable);
}  // namespace probgrasp::cli
