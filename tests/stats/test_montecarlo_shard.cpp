// Sharded Monte Carlo runs (montecarlo --shard i/n, tools/slurm): all shards combined give
// the bits of one process, for any shard count (more shards than chunks included), through
// the shard file's JSON; a missing, repeated or foreign shard is refused.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/stats/montecarlo.hpp"

using namespace probgrasp;
using namespace probgrasp::stats;

namespace {
const sensor::AhnD435Model kD435;

MonteCarloParams smallGrid() {
  MonteCarloParams p;
  p.trials = 4500;        // 5 chunks, the last one partial
  p.trace_trials = 2300;  // traced trials reach into chunk 2
  p.n_tau0 = 3;
  p.n_v0 = 4;
  p.measurements = 8;
  p.trace_cells = {{1, 2}};
  return p;
}

std::vector<MonteCarloShard> shardsThroughJson(const MonteCarloParams& p, int n) {
  std::vector<MonteCarloShard> out;
  for (int i = n; i >= 1; --i)  // any order
    out.push_back(monteCarloShardFromJson(nlohmann::json::parse(toJson(simulateMonteCarloShard(p, kD435, i, n)).dump()),
                                          "shard" + std::to_string(i)));
  return out;
}
}  // namespace

TEST(MonteCarloShard, CombinedShardsEqualOneRunBitForBit) {
  const MonteCarloParams p = smallGrid();
  const std::string one = toJson(runMonteCarlo(p, kD435)).dump();
  for (int n : {1, 2, 3, 5, 7}) {
    const auto shards = shardsThroughJson(p, n);
    EXPECT_EQ(toJson(combineMonteCarloShards(shards, {})).dump(), one) << n << " shards";
  }
}

TEST(MonteCarloShard, ShardsCoverContiguousChunkRanges) {
  const MonteCarloParams p = smallGrid();
  ASSERT_EQ(monteCarloChunks(p), 5u);
  const auto s1 = simulateMonteCarloShard(p, kD435, 1, 3), s2 = simulateMonteCarloShard(p, kD435, 2, 3),
             s3 = simulateMonteCarloShard(p, kD435, 3, 3);
  EXPECT_EQ(s1.chunk_begin, 0u);
  EXPECT_EQ(s1.chunk_end, s2.chunk_begin);
  EXPECT_EQ(s2.chunk_end, s3.chunk_begin);
  EXPECT_EQ(s3.chunk_end, 5u);
  EXPECT_TRUE(s1.has_traces);  // shard 1 traces for the run, also beyond its own chunks
  EXPECT_EQ(s1.traced_trials, 2300u);
  EXPECT_FALSE(s2.has_traces);
  EXPECT_FALSE(s3.has_traces);
}

TEST(MonteCarloShard, IndependentOfTheThreadCount) {
  const MonteCarloParams p = smallGrid();
  setThreadCount(1);
  const std::string a = toJson(simulateMonteCarloShard(p, kD435, 1, 2)).dump();
  setThreadCount(3);
  const std::string b = toJson(simulateMonteCarloShard(p, kD435, 1, 2)).dump();
  setThreadCount(0);
  EXPECT_EQ(a, b);
}

TEST(MonteCarloShard, MissingRepeatedOrForeignShardsAreRefused) {
  const MonteCarloParams p = smallGrid();
  auto shards = shardsThroughJson(p, 3);
  auto missing = shards;
  missing.pop_back();
  EXPECT_THROW(combineMonteCarloShards(missing, {"a", "b"}), DataError);
  auto repeated = shards;
  repeated[0] = repeated[1];
  EXPECT_THROW(combineMonteCarloShards(repeated, {}), DataError);
  MonteCarloParams other = p;
  other.seed = 2;
  auto foreign = shards;
  foreign[1] = simulateMonteCarloShard(other, kD435, foreign[1].index, 3);
  EXPECT_THROW(combineMonteCarloShards(foreign, {}), DataError);
  EXPECT_THROW(simulateMonteCarloShard(p, kD435, 4, 3), UsageError);
  EXPECT_THROW(monteCarloShardFromJson(nlohmann::json{{"kind", "probgrasp-eval-results"}}, "x.json"), DataError);
}
