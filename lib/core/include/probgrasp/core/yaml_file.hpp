#pragma once
// YAML files as every loader reads them: a parse error or a duplicated key is a DataError
// naming the file and the line. yaml-cpp keeps both entries of a duplicated key and its
// look-up returns the first one, so `voxel_size_m: 0.001` written twice would silently use
// the first value. Header-only: included only by modules that link yaml-cpp (core does not).
#include <initializer_list>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp {

/// Throws DataError("source: line N: a.b: duplicate key (first on line M)") for the first
/// key that appears twice in any map of `node`; `path` is the dotted prefix for messages.
inline void refuseDuplicateYamlKeys(const YAML::Node& node, const std::string& source, const std::string& path = "") {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
      const std::string dotted = path.empty() ? key : path + "." + key;
      if (kv.first.IsScalar() && !seen.insert(key).second) {
        int first_line = 0;
        for (const auto& other : node)
          if (other.first.IsScalar() && other.first.Scalar() == key) {
            first_line = other.first.Mark().line + 1;
            break;
          }
        throwDataError(source, "line " + std::to_string(kv.first.Mark().line + 1) + ": " + dotted,
                       "duplicate key (first on line " + std::to_string(first_line) + ")");
      }
      refuseDuplicateYamlKeys(kv.second, source, dotted);
    }
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i)
      refuseDuplicateYamlKeys(node[i], source, path + "[" + std::to_string(i) + "]");
  }
}

/// Throws DataError("source: field.key: unknown key (expected a, b, ...)") for the first key
/// of the map `node` not in `allowed`: a misspelt key would otherwise keep its default
/// silently. `field` is the dotted path of `node` ("" at the top level).
inline void refuseUnknownYamlKeys(const YAML::Node& node, std::initializer_list<const char*> allowed,
                                  const std::string& source, const std::string& field) {
  if (!node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (known) continue;
    std::string expected;
    for (const char* a : allowed) expected += (expected.empty() ? "" : ", ") + std::string(a);
    throwDataError(source, field.empty() ? key : field + "." + key, "unknown key (expected " + expected + ")");
  }
}

/// YAML::LoadFile with the errors above; a missing file is a DataError naming it.
inline YAML::Node loadYamlFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throwDataError(path, "", "cannot open the YAML file");
  } catch (const YAML::Exception& e) {
    throwDataError(path, "line " + std::to_string(e.mark.line + 1), "invalid YAML: " + e.msg);
  }
  refuseDuplicateYamlKeys(root, path);
  return root;
}

}  // namespace probgrasp
