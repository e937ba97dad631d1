// Input detection by content (inputs.hpp).
#include "probgrasp/report/inputs.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace fs = std::filesystem;

namespace probgrasp::report {
namespace {

// The "command" values of the toolkit's JSON results and what the report makes of them.
const std::pair<const char*, InputKind> kCommands[] = {{"montecarlo", InputKind::MonteCarlo},
                                                       {"control fig41", InputKind::Fig41},
                                                       {"robot collision-map bench", InputKind::CollisionBench},
                                                       {"grasp", InputKind::Grasp},
                                                       {"replay", InputKind::Replay},
                                                       {"nbv", InputKind::Nbv},
                                                       {"sim", InputKind::SimTrials},
                                                       {"fuse", InputKind::Fuse}};

std::string knownList() {
  std::string s = "kind probgrasp-eval-results";
  for (const auto& [c, k] : kCommands) s += std::string(", command '") + c + "'";
  return s;
}

InputKind jsonKind(const nlohmann::json& j, const std::string& src) {
  if (!j.is_object()) throwDataError(src, "", "a JSON result must be an object");
  if (j.contains("kind")) {
    if (j["kind"] == "probgrasp-eval-results") return InputKind::EvalResults;
    throwDataError(src, "kind", "unknown result kind " + j["kind"].dump() + " (known: " + knownList() + ")");
  }
  if (j.contains("command") && j["command"].is_string()) {
    const std::string c = j["command"].get<std::string>();
    for (const auto& [name, k] : kCommands)
      if (c == name) return k;
    throwDataError(src, "command", "the report cannot show results of '" + c + "' (known: " + knownList() + ")");
  }
  if (j.contains("outcome")) return InputKind::SimTrials;                               // one trial object
  if (j.contains("results") && j["results"].is_array()) return InputKind::EvalResults;  // older eval files
  throwDataError(src, "command", "missing: not a probgrasp result (known: " + knownList() + ")");
}

}  // namespace

std::string kindName(InputKind k) {
  switch (k) {
    case InputKind::EvalResults:
      return "eval";
    case InputKind::MonteCarlo:
      return "montecarlo";
    case InputKind::Fig41:
      return "fig41";
    case InputKind::CollisionBench:
      return "collision-map-bench";
    case InputKind::Grasp:
      return "grasp";
    case InputKind::Replay:
      return "replay";
    case InputKind::Nbv:
      return "nbv";
    case InputKind::SimTrials:
      return "sim";
    case InputKind::Fuse:
      return "fuse";
    case InputKind::Ply:
      return "ply";
    case InputKind::Volume:
      return "volume";
    case InputKind::Dataset:
      return "dataset";
  }
  return "?";
}

DetectedInput detectDocument(const std::string& source, nlohmann::json json) {
  DetectedInput d;
  d.source = source;
  d.kind = jsonKind(json, source);
  d.json =
      d.kind == InputKind::SimTrials && json.is_object() ? nlohmann::json::array({std::move(json)}) : std::move(json);
  return d;
}

DetectedInput detectInput(const std::string& input) {
  DetectedInput d;
  d.source = input;
  std::error_code ec;
  if (!fs::is_regular_file(input, ec)) {
    // Not a file: a dataset spec (synth:, robi:, dir:, bag:) contributes its camera poses.
    if (input.find(':') != std::string::npos && !fs::exists(input, ec)) {
      try {
        io::parseDatasetSpec(input);
      } catch (const Error&) {
        throwDataError(input, "", "neither a file nor a dataset spec");
      }
      d.kind = InputKind::Dataset;
      return d;
    }
    throwDataError(input, "", fs::is_directory(input, ec) ? "is a directory, expected a file" : "file not found");
  }
  std::ifstream in(input, std::ios::binary);
  if (!in) throwDataError(input, "", "cannot open");
  char magic[8] = {};
  in.read(magic, 8);
  const std::string head(magic, static_cast<size_t>(in.gcount()));
  if (head.rfind("ply", 0) == 0 && head.size() > 3 && (head[3] == '\n' || head[3] == '\r')) {
    d.kind = InputKind::Ply;
    return d;
  }
  if (head == "PGVOLUME") {
    d.kind = InputKind::Volume;
    return d;
  }
  in.clear();
  in.seekg(0);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::string whole_error;
  nlohmann::json whole;
  bool parsed = false;
  try {
    whole = nlohmann::json::parse(text);
    parsed = true;
  } catch (const nlohmann::json::parse_error& e) {
    // One JSON object per line (sim trials): every non-blank line must parse.
    whole_error = e.what();
  }
  if (parsed) return detectDocument(input, std::move(whole));
  nlohmann::json lines = nlohmann::json::array();
  std::istringstream ls(text);
  std::string line;
  size_t n = 0;
  while (std::getline(ls, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      if (lines.empty())
        throwDataError(input, "", "not JSON, JSON lines, PLY or a probgrasp volume (" + whole_error + ")");
      throwDataError(input, "line " + std::to_string(n), std::string("invalid JSON: ") + e.what());
    }
    if (!j.is_object() || !j.contains("outcome"))
      throwDataError(input, "line " + std::to_string(n) + ": outcome", "missing: not a probgrasp sim trials file");
    lines.push_back(std::move(j));
  }
  if (lines.empty()) throwDataError(input, "", "empty file");
  d.kind = InputKind::SimTrials;
  d.json = std::move(lines);
  return d;
}

}  // namespace probgrasp::report
