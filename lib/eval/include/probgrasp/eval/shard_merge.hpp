#pragma once
// Merging the outputs of sharded runs into the single-process output, byte for byte
// (`probgrasp merge`, tools/slurm): the eval results file of `eval --shard i/n` and the
// trial lines of `sim --shard i/n`. (Monte Carlo shards: stats::combineMonteCarloShards.)
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace probgrasp::eval {

/// The results file `eval --out` writes for the whole scene list, from the n files of
/// `eval --shard i/n` (any order; `eval --holdout K` results files alike, not mixed with eval ones). Shard i holds the
/// scenes k with k mod n = i - 1, so scene k of the full list is entry k / n of shard k mod n + 1. Throws DataError
/// naming the source of a missing, repeated or foreign shard (other n, parameters, seed or version). A "timing" object
/// (--timing) is wall-clock and is left out.
nlohmann::json mergeEvalShards(const std::vector<nlohmann::json>& shards, const std::vector<std::string>& sources);

/// The JSONL text of one `sim` run from the texts of its shards: every line kept byte for
/// byte, ordered by its "trial" index, which must run 0, 1, ... without gap or repeat
/// (a missing trailing shard cannot be told from the lines: pass all shards).
std::string mergeSimShards(const std::vector<std::string>& texts, const std::vector<std::string>& sources);

}  // namespace probgrasp::eval
