// Merging shard outputs into the single-process output (eval/shard_merge.hpp): eval
// results files split as `eval --shard i/n` splits the scene list (scene k in shard
// k mod n + 1), and sim trial lines; malformed shard sets are refused naming the file.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/shard_merge.hpp"

using namespace probgrasp;
using namespace probgrasp::eval;

namespace {
// A results file of `scenes` (indices into 0..S-1) with two variants each, as eval writes it.
nlohmann::json resultsFile(const std::vector<int>& scenes, const std::string& shard) {
  nlohmann::json results = nlohmann::json::array(), list = nlohmann::json::array();
  for (int k : scenes) {
    const std::string name = "scene_" + std::to_string(k);
    for (const char* v : {"proposed", "traditional"})
      results.push_back({{"scene", name}, {"variant", v}, {"me_mm", 0.1 * k + (v[0] == 'p' ? 0.01 : 0.02)}});
    list.push_back({{"name", name}, {"spec", "synth:bin?scene=" + std::to_string(k)}});
  }
  return {{"kind", "probgrasp-eval-results"},
          {"results", results},
          {"scenes", list},
          {"parameters", {{"inlier_threshold_m", 0.002}}},
          {"shard", shard},
          {"probgrasp_version", "x"},
          {"seed", 1}};
}

std::vector<int> shardScenes(int total, int i, int n) {
  std::vector<int> out;
  for (int k = 0; k < total; ++k)
    if (k % n == i - 1) out.push_back(k);
  return out;
}
}  // namespace

TEST(EvalShardMerge, InterleavesTheShardsBackIntoListOrder) {
  const int total = 7;
  std::vector<int> all(total);
  for (int k = 0; k < total; ++k) all[k] = k;
  const std::string single = resultsFile(all, "1/1").dump(2);
  for (int n : {1, 2, 3, 7, 9}) {  // 9 shards for 7 scenes: two shards are empty
    std::vector<nlohmann::json> shards;
    std::vector<std::string> names;
    for (int i = n; i >= 1; --i) {
      shards.push_back(resultsFile(shardScenes(total, i, n), std::to_string(i) + "/" + std::to_string(n)));
      names.push_back("s" + std::to_string(i) + ".json");
    }
    EXPECT_EQ(mergeEvalShards(shards, names).dump(2), single) << n << " shards";
  }
}

TEST(EvalShardMerge, RefusesIncompleteOrForeignShards) {
  const auto s1 = resultsFile(shardScenes(5, 1, 2), "1/2"), s2 = resultsFile(shardScenes(5, 2, 2), "2/2");
  EXPECT_THROW(mergeEvalShards({s1}, {"s1.json"}), DataError);
  EXPECT_THROW(mergeEvalShards({s1, s1}, {"s1.json", "again.json"}), DataError);
  auto other = s2;
  other["seed"] = 2;
  EXPECT_THROW(mergeEvalShards({s1, other}, {"s1.json", "other.json"}), DataError);
  auto three = s2;
  three["shard"] = "2/3";
  EXPECT_THROW(mergeEvalShards({s1, three}, {"s1.json", "three.json"}), DataError);
  try {
    mergeEvalShards({s1, other}, {"s1.json", "other.json"});
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("other.json"), std::string::npos) << e.what();
  }
  auto timed = s1;
  timed["timing"] = {{"eval", 1.0}};
  EXPECT_FALSE(mergeEvalShards({timed, s2}, {"a", "b"}).contains("timing"));
}

TEST(SimShardMerge, OrdersLinesByTrialKeepingTheirBytes) {
  const std::string a = "{\"trial\":0,\"x\":1.50}\n{\"trial\":1, \"x\":2}\n";
  const std::string b = "{\"trial\":2,\"x\":3}\n";
  EXPECT_EQ(mergeSimShards({b, a}, {"b.jsonl", "a.jsonl"}), a + b);
  EXPECT_THROW(mergeSimShards({b}, {"b.jsonl"}), DataError);     // trials 0 and 1 missing
  EXPECT_THROW(mergeSimShards({a, a}, {"a", "a2"}), DataError);  // repeated trials
  EXPECT_THROW(mergeSimShards({"not json\n"}, {"x.jsonl"}), DataError);
  EXPECT_THROW(mergeSimShards({"{\"x\":1}\n"}, {"x.jsonl"}), DataError);
}
