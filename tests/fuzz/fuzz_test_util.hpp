#pragma once
// Scratch files and the expected-error check of the declared-size and reproducer tests.
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::fuzz_test {

namespace fs = std::filesystem;

/// `bytes` in a fresh file NAME under the test's scratch folder.
inline fs::path writeBytes(const std::string& name, const std::string& bytes) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir =
      fs::path(PROBGRASP_TEST_TMP) / "fuzz" / (std::string(info->test_suite_name()) + "." + info->name());
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  return p;
}

inline std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The bytes of a repository file (a reproducer under tests/fuzz/); a missing file fails.
inline std::string repoBytes(const std::string& rel) {
  const fs::path p = fs::path(PROBGRASP_SOURCE_DIR) / rel;
  if (!fs::exists(p)) throw std::runtime_error("repository data missing: " + p.string());
  return readBytes(p);
}

/// Runs `f`; expects a DataError whose message contains every one of `parts`.
template <typename F>
void expectDataError(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error thrown";
  } catch (const DataError& e) {
    const std::string msg = e.what();
    for (const auto& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a DataError: " << e.what();
  }
}

inline std::string le32(std::uint32_t v) {
  return std::string{static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
                     static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 24) & 0xff)};
}

}  // namespace probgrasp::fuzz_test
