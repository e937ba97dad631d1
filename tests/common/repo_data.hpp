#pragma once
// Data files the tests read from the repository (datasets/, tests/data/). A missing file
// is a failure naming it, never a skip: a clone that lacks the data must not pass.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace probgrasp::test_support {

/// PROBGRASP_SOURCE_DIR / rel; throws (the test fails) when it does not exist.
inline std::filesystem::path repoPath(const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(PROBGRASP_SOURCE_DIR) / rel;
  if (!std::filesystem::exists(p)) throw std::runtime_error("repository data missing: " + p.string());
  return p;
}

/// tests/data/golden/NAME parsed as JSON (the independent reference values).
inline nlohmann::json goldenJson(const std::string& name) {
  const std::filesystem::path p = repoPath("tests/data/golden/" + name);
  std::ifstream in(p);
  nlohmann::json j;
  in >> j;
  return j;
}

}  // namespace probgrasp::test_support
