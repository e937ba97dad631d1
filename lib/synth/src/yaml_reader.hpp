#pragma once
// Typed reads of the synth YAML configs with errors naming the file and the dotted key
// (configs/synth/bin.yaml, configs/synth/tabletop.yaml).
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::synth::detail {

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}
  double number(const YAML::Node& sec, const std::string& section, const char* key, double fallback) const {
    const YAML::Node v = sec[key];
    if (!v) return fallback;
    try {
      const double x = v.as<double>();
      if (!std::isfinite(x)) throwDataError(file_, section + "." + key, "must be finite");
      return x;
    } catch (const YAML::Exception&) {
      throwDataError(file_, section + "." + key, "must be a number");
    }
  }
  int integer(const YAML::Node& sec, const std::string& section, const char* key, int fallback) const {
    const YAML::Node v = sec[key];
    if (!v) return fallback;
    try {
      return v.as<int>();
    } catch (const YAML::Exception&) {
      throwDataError(file_, section + "." + key, "must be an integer");
    }
  }
  void allow(const YAML::Node& sec, const std::string& section, std::initializer_list<const char*> keys) const {
    if (!sec.IsMap()) throwDataError(file_, section, "must be a map");
    for (const auto& kv : sec) {
      const std::string k = kv.first.as<std::string>();
      bool ok = false;
      for (const char* a : keys) ok = ok || k == a;
      if (!ok) throwDataError(file_, section.empty() ? k : section + "." + k, "unknown key");
    }
  }

 private:
  std::string file_;
};

}  // namespace probgrasp::synth::detail
