#pragma once
// Runs the probgrasp binary (PROBGRASP_CLI, defined by the CLI test targets) with a shell
// command line and captures stdout (and stderr when asked) and the exit code.
#include <cstdio>
#include <string>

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

}  // namespace probgrasp::test_support
