// `probgrasp merge SHARD... --out FILE`: the outputs of a sharded run (`eval --shard i/n`,
// `montecarlo --shard i/n`, `sim --shard i/n`) combined into exactly the bytes the
// single-process run's `--out FILE` writes (tools/slurm runs the shards as job arrays).
// The kind is told from the first file: eval results JSON, Monte Carlo shard JSON, or
// sim trial lines (JSONL).
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/holdout_table.hpp"
#include "probgrasp/eval/shard_merge.hpp"
#include "probgrasp/stats/montecarlo.hpp"

namespace probgrasp::cli {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwDataError(path, "", "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throwDataError(path, "", "read failed");
  return ss.str();
}

// A whole-file JSON document, or nullopt-like null for JSONL (several documents).
nlohmann::json parseDocument(const std::string& text) {
  return nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
}

std::string mergeMonteCarlo(const std::vector<nlohmann::json>& docs, const std::vector<std::string>& files) {
  std::vector<stats::MonteCarloShard> shards;
  for (size_t i = 0; i < docs.size(); ++i) {
    shards.push_back(stats::monteCarloShardFromJson(docs[i], files[i]));
    for (const char* key : {"sensor_parameters", "seed", "probgrasp_version"})
      if (docs[i].value(key, nlohmann::json()) != docs[0].value(key, nlohmann::json()))
        throwDataError(files[i], key, "differs from " + files[0] + ": not a shard of the same run");
  }
  const stats::MonteCarloResult r = stats::combineMonteCarloShards(shards, files);
  // As cmd_montecarlo + emitResult write the single-process result.
  nlohmann::json j = stats::toJson(r);
  j["sensor"] = docs[0].at("sensor_parameters");
  j["probgrasp_version"] = docs[0].at("probgrasp_version");
  j["seed"] = docs[0].at("seed");
  return j.dump(2) + "\n";
}

void registerMerge(CLI::App& app, GlobalOptions& g) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "merge",
      "Merge the shard outputs of `eval --shard i/n`, `montecarlo --shard i/n` or `sim --shard i/n` (all n, any "
      "order) into the bytes the single-process run writes with --out (eval/montecarlo: without --timing; sim: "
      "with --no-wall-times)");
  sub->add_option("shards", *files, "The shard files (--out of each shard)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", *out, "Write the merged output here (atomically); default stdout");
  sub->callback([files, out, &g] {
    setAction([files, out, &g] {
      (void)g;
      std::vector<std::string> texts;
      std::vector<nlohmann::json> docs;
      for (const auto& f : *files) {
        texts.push_back(slurp(f));
        docs.push_back(parseDocument(texts.back()));
      }
      const auto& first = docs.front();
      const std::string kind = first.is_object() ? first.value("kind", "") : "";
      std::string text;
      if (kind == "probgrasp-eval-results" || kind == eval::kHoldoutResultsKind) {
        for (size_t i = 0; i < docs.size(); ++i)
          if (docs[i].is_discarded()) throwDataError((*files)[i], "", "not JSON");
        text = eval::mergeEvalShards(docs, *files).dump(2) + "\n";
      } else if (kind == "probgrasp-montecarlo-shard") {
        for (size_t i = 0; i < docs.size(); ++i)
          if (docs[i].is_discarded()) throwDataError((*files)[i], "", "not JSON");
        text = mergeMonteCarlo(docs, *files);
      } else if (first.is_discarded() || first.contains("trial")) {
        text = eval::mergeSimShards(texts, *files);  // JSONL: one trial per line
      } else {
        throwDataError(files->front(), "kind", "not an eval results, montecarlo shard or sim trials file");
      }
      if (out->empty())
        std::cout << text << std::flush;
      else
        writeFileAtomically(*out, text);
    });
  });
}

}  // namespace
PROBGRASP_REGISTER_COMMAND(merge, registerMerge);
}  // namespace probgrasp::cli
