// `probgrasp eval --holdout K` (cmd_eval_holdout.hpp, lib/eval holdout.hpp): without --out
// or --json the held-out table (Markdown) on stdout; --json: the results JSON on stdout;
// --out FILE: the results JSON in FILE (stdout quiet unless --print-tables).
#include "cmd_eval_holdout.hpp"

#include <iostream>

#include "field_flags.hpp"
#include "probgrasp/core/output_set.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/eval/holdout.hpp"

namespace probgrasp::cli {

void runEvalHoldout(const EvalHoldoutRun& run, GlobalOptions& g) {
  const eval::EvalParams& ep = *run.eval_params;
  eval::HoldoutParams p;
  p.every_k = run.every_k;
  p.variants = ep.variants;
  p.fusion = ep.fusion;
  p.error_sigma = ep.error_sigma;
  p.jobs = ep.jobs;
  p.shard_index = ep.shard_index;
  p.shard_count = ep.shard_count;
  p.config_dir = ep.config_dir;
  p.timing = ep.timing;
  const size_t units = eval::selectShard(run.scenes, p.shard_index, p.shard_count).size() *
                       (p.variants.empty() ? fusion::allVariants().size() : p.variants.size());
  Progress progress("eval --holdout", units);
  const FieldFlags flags = {{"HoldoutParams::every_k", "--holdout"}};
  nlohmann::json result = withFlagNames(
      flags, [&] { return eval::runHoldout(run.scenes, p, &g.timer, [&progress] { progress.advance(); }); });
  progress.finish();
  if (!run.out.empty()) {
    OutputSet outputs;
    emitResult(result, run.out, g);
    outputs.commit();
  } else if (run.json) {
    emitResult(result, "", g);
  }
  if (run.out.empty() ? !run.json : run.print_tables) {
    // From the JSON round trip, so that `probgrasp table R.json --kind holdout` prints the same bytes.
    const auto doc = nlohmann::json::parse(result.dump());
    std::cout << "## Held-out depth prediction (every " << run.every_k << "-th frame)\n\n"
              << eval::renderHoldoutTable({doc}, {"results"}, eval::TableFormat::Markdown) << std::flush;
  }
}

}  // namespace probgrasp::cli
