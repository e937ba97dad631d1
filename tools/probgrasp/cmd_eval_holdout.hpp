#pragma once
// `probgrasp eval --holdout K` (cmd_eval_holdout.cpp): the held-out depth evaluation of
// the scenes `eval` resolved, with its output rules (--out, --json, --print-tables).
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "probgrasp/eval/pipeline.hpp"

namespace probgrasp::cli {

struct EvalHoldoutRun {
  int every_k = 0;
  std::vector<eval::EvalScene> scenes;
  const eval::EvalParams* eval_params = nullptr;  ///< variants, fusion keys, jobs, shard, config dir, timing
  std::string out;
  bool json = false, print_tables = false;
};

void runEvalHoldout(const EvalHoldoutRun& run, GlobalOptions& g);

}  // namespace probgrasp::cli
