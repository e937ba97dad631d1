#pragma once
// A command's files and its JSON summary committed together (core/output_set.hpp): the
// summary file is one more output of the set; a summary for stdout is printed only after
// the files are in place, so nothing claims outputs that a failure removed.
#include <string>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "probgrasp/core/output_set.hpp"

namespace probgrasp::cli {

inline void commitWithSummary(OutputSet& outputs, const nlohmann::json& summary, const std::string& summary_out,
                              const GlobalOptions& g) {
  if (!summary_out.empty()) emitResult(summary, summary_out, g);
  outputs.commit();
  if (summary_out.empty()) emitResult(summary, "", g);
}

}  // namespace probgrasp::cli
