#pragma once
// YAML configuration files as JSON, so that the libraries' JSON parameter readers
// (fusion::applyFusionConfig, explore::applyExploreConfig, ...) read YAML configs too.
//
// Scalar rules (the YAML 1.2 core schema, for plain scalars only):
//   null, Null, NULL, ~ and empty      -> null
//   true, True, TRUE, false, ...       -> boolean
//   [-+]?[0-9]+                        -> integer (a double where it does not fit int64)
//   [-+]?(.[0-9]+|[0-9]+(.[0-9]*)?)([eE][-+]?[0-9]+)?, [-+]?.inf, .nan -> double
//   anything else, and every quoted scalar ('5', "true") -> string
// Maps become objects (keys as strings), sequences arrays.
#include <string>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

namespace probgrasp::io {

nlohmann::json yamlToJson(const YAML::Node& node);

/// The whole file as JSON. Throws DataError naming the file (and the line of a YAML
/// syntax error) when it cannot be read or parsed.
nlohmann::json yamlFileToJson(const std::string& path);

}  // namespace probgrasp::io
