#pragma once
// What a report input is, decided by content (not by file name): the first bytes
// ("ply", "PGVOLUME"), then the JSON's "kind" / "command" key; a file of one JSON object
// per line is a simulation trials file. A string that is not a file but parses as a
// dataset spec (KIND:PATH?...) contributes its camera path and frusta.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace probgrasp::report {

enum class InputKind {
  EvalResults,     ///< `probgrasp eval --out` (kind probgrasp-eval-results)
  MonteCarlo,      ///< `probgrasp montecarlo`
  Fig41,           ///< `probgrasp control fig41`
  CollisionBench,  ///< `probgrasp robot collision-map bench` (Fig 38)
  Grasp,           ///< `probgrasp grasp`
  Replay,          ///< `probgrasp replay`
  Nbv,             ///< `probgrasp nbv`
  SimTrials,       ///< `probgrasp sim` JSONL (one trial per line)
  Fuse,            ///< `probgrasp fuse` summary
  Ply,             ///< PLY cloud or mesh
  Volume,          ///< `.pgv` volume file
  Dataset,         ///< a dataset spec (camera poses)
};

struct DetectedInput {
  InputKind kind = InputKind::Ply;
  std::string source;   ///< the input as given
  nlohmann::json json;  ///< the parsed document (JSON kinds; SimTrials: array of lines)
};

std::string kindName(InputKind kind);

/// Detects and (for JSON kinds) parses one input. Throws DataError naming the input and
/// the field: missing file, unreadable content, a JSON object of unknown kind.
DetectedInput detectInput(const std::string& input);

/// The kind of a JSON document already parsed (`source` names it in errors).
DetectedInput detectDocument(const std::string& source, nlohmann::json json);

}  // namespace probgrasp::report
