// `probgrasp table R.json... --kind reconstruction|uncertainty --format md|csv|latex`:
// Tables 4 and 5 (thesis 3.3.1) from one or more `probgrasp eval` results files (shards
// are merged). The layout and aggregation are documented in lib/eval/include/probgrasp/eval/table.hpp.
#include <iostream>

#include "cli_common.hpp"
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
                  "--kind sim")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option(
         "--kind", args->kind,
         "reconstruction = Table 4 (point distance mm, outliers %, completeness %, F-score % per bin x "
         "category and Total); uncertainty = Table 5 (ME mm, WE mm, WE/ME per variant; ME and WE are the mean and "
         "the 1/sigma-weighted mean of the point errors over the UNTHRESHOLDED noisy cloud, 3.3.1); sim = "
         "Table 10 from "
         "`probgrasp sim` trial lines (SR, FR, AR, ST, D with 95 % "
         "intervals per setup and policy)")
      ->check(CLI::IsMember({"reconstruction", "uncertainty", "sim"}))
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
      if (args->kind == "sim") {
        std::vector<nlohmann::json> trials;
        for (const auto& f : args->files)
          for (auto& t : eval::readJsonLines(f)) trials.push_back(std::move(t));
        std::cout << eval::renderSimTable(trials, eval::parseTableFormat(args->format)) << std::flush;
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
