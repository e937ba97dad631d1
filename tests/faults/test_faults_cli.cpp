// Faults during runs, through the CLI (issue 19 part 4, CLI.md "no partial output"):
//  - SIGINT / SIGTERM mid-run of eval, montecarlo, fuse --out-volume and a collision-map
//    build: exit 128 + signal, a message, no output file and no temporary left;
//  - an unwritable output (a folder nobody can create files in, /proc, also for root) among
//    several outputs of fuse and raycast: exit 1 naming it, none of the other outputs left;
//  - a full disk (RLIMIT_FSIZE: writes beyond the limit fail as on a full file system,
//    deterministic and without mounting): exit 1 naming the file, nothing left.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/resource.h>
#include <sys/wait.h>

#include "../common/cli_run.hpp"
#include "../common/dir_entries.hpp"

namespace fs = std::filesystem;
using probgrasp::test_support::dirEntries;
using probgrasp::test_support::makeScratchDir;
using probgrasp::test_support::slurp;

namespace {

const fs::path& scratch() {
  static const fs::path p = makeScratchDir("faults_cli");
  return p;
}

fs::path freshDir(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + " ";
  return s;
}

struct Child {
  pid_t pid = -1;
  fs::path err;
};

// Starts probgrasp with `args` (argv, no shell) in `dir`, stderr to dir/../NAME.err;
// `fsize_limit` > 0 sets RLIMIT_FSIZE and ignores SIGXFSZ (a full disk).
Child start(const std::vector<std::string>& args, const fs::path& err, long fsize_limit = 0) {
  Child c;
  c.err = err;
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1);
    if (fsize_limit > 0) {
      const rlimit lim{static_cast<rlim_t>(fsize_limit), static_cast<rlim_t>(fsize_limit)};
      ::setrlimit(RLIMIT_FSIZE, &lim);
      ::signal(SIGXFSZ, SIG_IGN);
    }
    std::vector<char*> argv;
    static std::string bin = PROBGRASP_CLI;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return c;
}

int waitExit(const Child& c, double timeout_s = 120) {
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      return -1000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int runToEnd(const std::vector<std::string>& args, const fs::path& err, long fsize_limit = 0) {
  return waitExit(start(args, err, fsize_limit));
}

// True once `sig` is in the blocked mask of process `pid` (Linux /proc/PID/status SigBlk).
bool waitForBlockedSignals(pid_t pid, int sig, double timeout_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(status, line))
      if (line.rfind("SigBlk:", 0) == 0 && (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1u) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Runs `args`, sends `sig` after `after_s` seconds, and checks the contract: the process
// was still running (mid-run), exits with 128 + sig, says so, and `out_dir` is empty.
void interruptMidRun(const std::vector<std::string>& args, const fs::path& out_dir, int sig, double after_s) {
  const fs::path err = out_dir.parent_path() / (out_dir.filename().string() + ".err");
  const Child c = start(args, err);
  // Loading the shared libraries can take seconds on a busy machine: wait until main() has
  // installed the interrupt handling (the signals appear in the blocked mask), then run on.
  ASSERT_TRUE(waitForBlockedSignals(c.pid, sig)) << slurp(err);
  std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
  int status = 0;
  ASSERT_EQ(::waitpid(c.pid, &status, WNOHANG), 0) << "finished before the signal: make the run longer\n" << slurp(err);
  ::kill(c.pid, sig);
  const int code = waitExit(c);
  const std::string msg = slurp(err);
  EXPECT_EQ(code, 128 + sig) << msg;
  EXPECT_NE(msg.find(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"), std::string::npos) << msg;
  EXPECT_TRUE(dirEntries(out_dir).empty()) << joined(dirEntries(out_dir));
}

const std::string kSmallScene = "synth:tabletop?object=cylinder&views=2&seed=1&frames_per_view=1";
// About 10 s of fusion on one core (more on a loaded machine): long enough to interrupt.
const std::string kLongScene = "synth:tabletop?object=cylinder&views=24&seed=1&frames_per_view=4";

}  // namespace

TEST(Interrupt, EvalSigint) {
  const fs::path d = freshDir("eval_sigint");
  interruptMidRun({"--quiet", "--threads", "1", "eval", "--variants", "proposed,traditional", "--voxel-size", "0.001",
                   "--out", (d / "results.json").string(), "--report", (d / "report").string()},
                  d, SIGINT, 1.5);
}

TEST(Interrupt, MonteCarloSigterm) {
  const fs::path d = freshDir("montecarlo_sigterm");
  interruptMidRun(
      {"--quiet", "--threads", "1", "montecarlo", "--trials", "10000000", "--out", (d / "mc.json").string()}, d,
      SIGTERM, 1.0);
}

TEST(Interrupt, FuseOutVolumeSigint) {
  const fs::path d = freshDir("fuse_sigint");
  interruptMidRun({"--quiet", "--threads", "1", "fuse", kLongScene, "--voxel-size", "0.001", "--out-cloud",
                   (d / "c.ply").string(), "--out-volume", (d / "v.pgv").string(), "--out", (d / "f.json").string()},
                  d, SIGINT, 1.5);
}

// About 25 s and 270 MB for the 30 deg jaco6 map.
TEST(Interrupt, CollisionMapBuildSigterm) {
  const fs::path d = freshDir("cmap_sigterm");
  interruptMidRun({"--quiet", "--threads", "1", "robot", "collision-map", "build", "--robot", "jaco6", "--step-deg",
                   "30", "--map", (d / "m.pgcmap").string()},
                  d, SIGTERM, 1.5);
}

// An unwritable later output: none of the command's outputs may appear.
namespace {
const std::string kUnwritable = "/proc";  // an existing folder no one can create files in, not even root

void expectOnlyFailure(int code, const fs::path& err, const std::string& path, const fs::path& d) {
  const std::string msg = slurp(err);
  EXPECT_EQ(code, 1) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << "the message must name " << path << ": " << msg;
  EXPECT_TRUE(dirEntries(d).empty()) << joined(dirEntries(d));
}
}  // namespace

TEST(UnwritableOutput, FuseLeavesNoCloudOrVolume) {
  const std::vector<std::pair<std::string, std::string>> cases = {{"--out-volume", kUnwritable + "/v.pgv"},
                                                                  {"--out-mesh", kUnwritable + "/m.ply"},
                                                                  {"--out", kUnwritable + "/f.json"}};
  for (const auto& [flag, path] : cases) {
    const fs::path d = freshDir("fuse_unwritable" + flag);
    std::vector<std::string> args = {"--quiet", "fuse", kSmallScene, "--out-cloud", (d / "c.ply").string()};
    for (const char* f : {"--out-volume", "--out-mesh", "--out"}) {
      args.push_back(f);
      args.push_back(f == flag ? path : (d / (std::string(f + 2) + ".out")).string());
    }
    const fs::path err = scratch() / ("fuse_unwritable" + flag + ".err");
    expectOnlyFailure(runToEnd(args, err), err, path, d);
  }
}

TEST(UnwritableOutput, RaycastLeavesNoDepthImage) {
  const fs::path src = freshDir("raycast_src");
  ASSERT_EQ(runToEnd({"--quiet", "fuse", kSmallScene, "--out-cloud", (src / "c.ply").string(), "--out-volume",
                      (src / "v.pgv").string(), "--out", (src / "f.json").string()},
                     scratch() / "raycast_src.err"),
            0)
      << slurp(scratch() / "raycast_src.err");
  {
    std::ofstream k(src / "k.yaml");
    k << "width: 64\nheight: 48\nfx: 60\nfy: 60\ncx: 32\ncy: 24\n";
    std::ofstream pose(src / "pose.txt");
    pose << "1 0 0 0\n0 1 0 0\n0 0 1 -0.5\n0 0 0 1\n";
  }
  const fs::path d = freshDir("raycast_unwritable");
  const std::string path = kUnwritable + "/r.json";
  const fs::path err = scratch() / "raycast_unwritable.err";
  const int code =
      runToEnd({"--quiet", "raycast", "--volume", (src / "v.pgv").string(), "--intrinsics", (src / "k.yaml").string(),
                "--pose", (src / "pose.txt").string(), "--out", (d / "depth.png").string(), "--out-json", path},
               err);
  expectOnlyFailure(code, err, path, d);
}

// A full disk: the cloud fits under the limit, the volume does not.
TEST(DiskFull, FuseLeavesNoPartialFile) {
  const fs::path ref = freshDir("diskfull_ref");
  ASSERT_EQ(runToEnd({"--quiet", "fuse", kSmallScene, "--out-cloud", (ref / "c.ply").string(), "--out-volume",
                      (ref / "v.pgv").string()},
                     scratch() / "diskfull_ref.err"),
            0)
      << slurp(scratch() / "diskfull_ref.err");
  const auto cloud = static_cast<long>(fs::file_size(ref / "c.ply")),
             volume = static_cast<long>(fs::file_size(ref / "v.pgv"));
  ASSERT_LT(cloud + 4096, volume);
  const fs::path d = freshDir("diskfull");
  const fs::path err = scratch() / "diskfull.err";
  const int code = runToEnd(
      {"--quiet", "fuse", kSmallScene, "--out-cloud", (d / "c.ply").string(), "--out-volume", (d / "v.pgv").string()},
      err, cloud + 4096);
  const std::string msg = slurp(err);
  EXPECT_EQ(code, 1) << msg;
  EXPECT_NE(msg.find((d / "v.pgv").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("disk full"), std::string::npos) << msg;
  EXPECT_TRUE(dirEntries(d).empty()) << joined(dirEntries(d));
}

TEST(UnwritableOutput, HandEyeLeavesNoTransform) {
  const fs::path data = fs::path(PROBGRASP_SOURCE_DIR) / "datasets" / "handeye" / "industrial_calibration_10x10";
  ASSERT_TRUE(fs::exists(data / "cal_data.yaml")) << "the hand-eye fixture is part of the repository";
  const fs::path d = freshDir("handeye_unwritable");
  const std::string path = kUnwritable + "/residuals.json";
  const fs::path err = scratch() / "handeye_unwritable.err";
  const int code =
      runToEnd({"--quiet", "handeye", "--data", data.string(), "--target", "mcircles:10x10:0.0254", "--intrinsics",
                (data / "intrinsics.yaml").string(), "--out", (d / "X.yaml").string(), "--residuals", path},
               err);
  expectOnlyFailure(code, err, path, d);
}
