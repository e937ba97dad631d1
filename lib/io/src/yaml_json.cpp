#include "probgrasp/io/yaml_json.hpp"

#include <cerrno>
#include <cstdlib>
#include <limits>
#include <regex>

#include "probgrasp/core/error.hpp"

namespace probgrasp::io {
namespace {

nlohmann::json plainScalar(const std::string& s) {
  static const std::regex null_re("null|Null|NULL|~|");
  static const std::regex bool_re("true|True|TRUE|false|False|FALSE");
  static const std::regex int_re("[-+]?[0-9]+");
  static const std::regex float_re("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex inf_re("[-+]?\\.(inf|Inf|INF)");
  static const std::regex nan_re("\\.(nan|NaN|NAN)");
  if (std::regex_match(s, null_re)) return nullptr;
  if (std::regex_match(s, bool_re)) return s[0] == 't' || s[0] == 'T';
  if (std::regex_match(s, int_re)) {
    errno = 0;
    const long long v = std::strtoll(s.c_str(), nullptr, 10);
    if (errno != ERANGE) return v;
    return std::strtod(s.c_str(), nullptr);
  }
  if (std::regex_match(s, float_re)) return std::strtod(s.c_str(), nullptr);
  if (std::regex_match(s, inf_re))
    return s[0] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  if (std::regex_match(s, nan_re)) return std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace

nlohmann::json yamlToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = yamlToJson(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : n) j.push_back(yamlToJson(e));
    return j;
  }
  if (n.IsScalar()) {
    // yaml-cpp tags a quoted scalar "!" and a plain one "?": quoting keeps a string.
    if (n.Tag() == "!") return n.Scalar();
    return plainScalar(n.Scalar());
  }
  return nullptr;  // a null node (`key:` with nothing after it)
}

nlohmann::json yamlFileToJson(const std::string& path) {
  try {
    return yamlToJson(YAML::LoadFile(path));
  } catch (const YAML::BadFile&) {
    throwDataError(path, "", "cannot read the file");
  } catch (const YAML::Exception& e) {
    throwDataError(path, "line " + std::to_string(e.mark.line + 1), "invalid YAML: " + e.msg);
  }
}

}  // namespace probgrasp::io
