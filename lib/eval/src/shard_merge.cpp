// Merging sharded eval results and sim trial lines (shard_merge.hpp).
#include "probgrasp/eval/shard_merge.hpp"

#include <cstdio>
#include <map>
#include <sstream>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/holdout_table.hpp"

namespace probgrasp::eval {
namespace {

void parseShardField(const nlohmann::json& j, const std::string& source, int& index, int& count) {
  const std::string text = j.contains("shard") && j.at("shard").is_string() ? j.at("shard").get<std::string>() : "";
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &index, &count, &tail) != 2 || count < 1 || index < 1 || index > count)
    throwDataError(source, "shard", "missing or not of the form i/n");
}

// Top-level keys that must agree between the shards of one run.
void requireSame(const nlohmann::json& a, const nlohmann::json& b, const char* key, const std::string& source,
                 const std::string& first) {
  const nlohmann::json none;
  if ((a.contains(key) ? a.at(key) : none) != (b.contains(key) ? b.at(key) : none))
    throwDataError(source, key, "differs from " + first + ": not a shard of the same run");
}

}  // namespace

nlohmann::json mergeEvalShards(const std::vector<nlohmann::json>& shards, const std::vector<std::string>& sources) {
  if (shards.empty()) throwUsageError("SHARD", "no shard files given");
  int index = 0, count = 0;
  std::vector<const nlohmann::json*> by_index;
  std::vector<std::string> source_of;
  for (size_t f = 0; f < shards.size(); ++f) {
    const auto& j = shards[f];
    const std::string& src = sources.at(f);
    const std::string kind = j.is_object() ? j.value("kind", "") : "";
    if (kind != "probgrasp-eval-results" && kind != kHoldoutResultsKind)
      throwDataError(src, "kind", "not a `probgrasp eval` results file");
    requireSame(j, shards[0], "kind", src, sources[0]);  // eval and eval --holdout shards do not mix
    int n = 0;
    parseShardField(j, src, index, n);
    if (f == 0) {
      count = n;
      by_index.assign(static_cast<size_t>(count), nullptr);
      source_of.assign(static_cast<size_t>(count), "");
    } else if (n != count) {
      throwDataError(src, "shard",
                     "is one of " + std::to_string(n) + " shards, " + sources[0] + " one of " + std::to_string(count));
    }
    for (const char* key : {"parameters", "seed", "probgrasp_version"}) requireSame(j, shards[0], key, src, sources[0]);
    if (by_index[index - 1])
      throwDataError(src, "shard", "shard " + std::to_string(index) + " also in " + source_of[index - 1]);
    for (const char* key : {"results", "scenes"})
      if (!j.contains(key) || !j.at(key).is_array()) throwDataError(src, key, "missing or not an array");
    by_index[index - 1] = &j;
    source_of[index - 1] = src;
  }
  size_t total = 0;
  for (int i = 0; i < count; ++i) {
    if (!by_index[i])
      throwDataError(sources[0], "shard", std::to_string(i + 1) + "/" + std::to_string(count) + " is missing");
    total += by_index[i]->at("scenes").size();
  }
  // Per shard, its results grouped by scene (consecutive entries of that scene's name).
  std::vector<std::vector<nlohmann::json>> grouped(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    const auto& scenes = by_index[i]->at("scenes");
    const auto& results = by_index[i]->at("results");
    size_t r = 0;
    for (const auto& s : scenes) {
      nlohmann::json group = nlohmann::json::array();
      const auto name = s.value("name", "");
      while (r < results.size() && results[r].value("scene", "") == name) group.push_back(results[r++]);
      grouped[i].push_back(std::move(group));
    }
    if (r != results.size()) throwDataError(source_of[i], "results", "entries not in the order of `scenes`");
  }
  nlohmann::json merged = *by_index[0];
  merged.erase("timing");
  nlohmann::json results = nlohmann::json::array(), scenes = nlohmann::json::array();
  for (size_t k = 0; k < total; ++k) {
    const size_t i = k % static_cast<size_t>(count), pos = k / static_cast<size_t>(count);
    if (pos >= grouped[i].size())
      throwDataError(source_of[i], "scenes",
                     "has " + std::to_string(grouped[i].size()) + " scenes; the shards do not split one list of " +
                         std::to_string(total));
    scenes.push_back(by_index[i]->at("scenes")[pos]);
    for (const auto& r : grouped[i][pos]) results.push_back(r);
  }
  merged["results"] = std::move(results);
  merged["scenes"] = std::move(scenes);
  merged["shard"] = "1/1";
  return merged;
}

std::string mergeSimShards(const std::vector<std::string>& texts, const std::vector<std::string>& sources) {
  if (texts.empty()) throwUsageError("SHARD", "no shard files given");
  std::map<long long, std::string> lines;
  std::map<long long, std::string> line_source;
  for (size_t f = 0; f < texts.size(); ++f) {
    std::istringstream in(texts[f]);
    std::string line;
    size_t number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty()) continue;
      const std::string where = sources.at(f) + ":" + std::to_string(number);
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const nlohmann::json::exception& e) {
        throwDataError(where, "", std::string("not a JSON line: ") + e.what());
      }
      if (!j.is_object() || !j.contains("trial") || !j.at("trial").is_number_integer())
        throwDataError(where, "trial", "missing or not an integer: not a `probgrasp sim` trial line");
      const long long t = j.at("trial").get<long long>();
      if (lines.count(t)) throwDataError(where, "trial", std::to_string(t) + " also in " + line_source[t]);
      lines[t] = line + "\n";
      line_source[t] = where;
    }
  }
  std::string out;
  long long expected = 0;
  for (const auto& [t, text] : lines) {
    if (t != expected)
      throwDataError(t < expected ? line_source[t] : sources[0], "trial",
                     "trial " + std::to_string(expected) + " is missing (a shard is not given)");
    out += text;
    ++expected;
  }
  return out;
}

}  // namespace probgrasp::eval
