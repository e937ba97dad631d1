#pragma once
// Runs the probgrasp binary (PROBGRASP_CLI, defined by the CLI test targets) with a shell
// command line and captures stdout (and stderr when asked) and the exit code.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <sys/wait.h>

namespace probgrasp::test_support {

struct CliRun {
  int code = -1;    ///< exit code; -1 when the process did not exit normally
  std::string out;  ///< stdout (plus stderr with with_stderr)
};

inline CliRun runCli(const std::string& args, bool with_stderr = false) {
  const std::string cmd = std::string(PROBGRASP_CLI) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// The whole file as bytes ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh folder PROBGRASP_TEST_TMP/<prefix>-<pid>: ctest runs the cases of one binary as
/// parallel processes, so each process gets its own.
inline std::filesystem::path makeScratchDir(const std::string& prefix) {
  const std::filesystem::path d =
      std::filesystem::path(PROBGRASP_TEST_TMP) / (prefix + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace probgrasp::test_support
