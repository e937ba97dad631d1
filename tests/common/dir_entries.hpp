#pragma once
// The names in a folder, sorted: "no file left behind" checks compare them.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace probgrasp::test_support {

inline std::vector<std::string> dirEntries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace probgrasp::test_support
