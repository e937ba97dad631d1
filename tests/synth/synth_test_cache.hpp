#pragma once
// Test support for synth datasets: a fresh cache folder per test (ctest runs the cases as
// parallel processes) and a byte-exact snapshot of a written folder.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "probgrasp/synth/synth.hpp"

namespace probgrasp::test_support {

/// An empty path under PROBGRASP_TEST_TMP, unique to this process.
inline std::filesystem::path freshDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::path(PROBGRASP_TEST_TMP) / (prefix + "-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d.parent_path());
  return d;
}

/// Each test gets its own PROBGRASP_CACHE_DIR.
class SynthCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cache_ = freshDir("synth", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ::setenv("PROBGRASP_CACHE_DIR", cache_.c_str(), 1);
    synth::registerDatasetKind();
  }
  void TearDown() override { std::filesystem::remove_all(cache_); }
  std::filesystem::path cache_;
};

/// Relative path -> contents of every regular file below `root`.
inline std::map<std::string, std::string> readTree(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    files[std::filesystem::relative(e.path(), root).string()] = ss.str();
  }
  return files;
}

}  // namespace probgrasp::test_support
