// OutputSet (all outputs of a command committed together) and the interrupt cleanup of
// temporary outputs (core/output_set.hpp, core/interrupt.hpp).
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include "../common/dir_entries.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/interrupt.hpp"
#include "probgrasp/core/output_set.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;
using probgrasp::test_support::dirEntries;

namespace {
fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / ("output_set-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(OutputSet, FilesAppearOnlyAtCommit) {
  const fs::path d = freshDir("commit");
  {
    OutputSet outputs;
    writeFileAtomically(d / "a.txt", "A");
    writeFileAtomically(d / "b.txt", "B");
    EXPECT_FALSE(fs::exists(d / "a.txt"));
    EXPECT_FALSE(fs::exists(d / "b.txt"));
    EXPECT_EQ(dirEntries(d).size(), 2u);  // the two temporaries
    outputs.commit();
  }
  EXPECT_EQ(dirEntries(d), (std::vector<std::string>{"a.txt", "b.txt"}));
  EXPECT_EQ(readAll(d / "a.txt"), "A");
  EXPECT_EQ(readAll(d / "b.txt"), "B");
}

TEST(OutputSet, ALaterFailureRemovesTheEarlierOutputs) {
  const fs::path d = freshDir("fail");
  writeFileAtomically(d / "old.txt", "old");  // outside a set: written at once
  EXPECT_THROW(
      {
        OutputSet outputs;
        writeFileAtomically(d / "a.txt", "A");
        writeFileAtomically(d / "old.txt", "new");
        writeFileAtomically(d / "missing" / "c.txt", "C");  // the folder does not exist
        outputs.commit();
      },
      DataError);
  EXPECT_EQ(dirEntries(d), std::vector<std::string>{"old.txt"});
  EXPECT_EQ(readAll(d / "old.txt"), "old");  // an existing file is only replaced by a commit
}

TEST(OutputSet, AFailingWriterLeavesNoTemporary) {
  const fs::path d = freshDir("writer");
  OutputSet outputs;
  EXPECT_THROW(writeFileAtomically(d / "a.bin", [](std::ostream&) { throw DataError("boom"); }), DataError);
  EXPECT_TRUE(dirEntries(d).empty());
  EXPECT_EQ(outputs.size(), 0u);
}

TEST(OutputSet, OneFileForTwoOutputsIsAUsageError) {
  const fs::path d = freshDir("twice");
  OutputSet outputs;
  writeFileAtomically(d / "a.txt", "1");
  EXPECT_THROW(writeFileAtomically(d / "." / "a.txt", "2"), UsageError);
}

TEST(OutputSet, ANestedSetCommitsIntoTheEnclosingOne) {
  const fs::path d = freshDir("nested");
  {
    OutputSet outer;
    {
      OutputSet inner;
      writeFileAtomically(d / "inner.txt", "I");
      inner.commit();
    }
    EXPECT_FALSE(fs::exists(d / "inner.txt"));
    writeFileAtomically(d / "outer.txt", "O");
    outer.commit();
  }
  EXPECT_EQ(dirEntries(d), (std::vector<std::string>{"inner.txt", "outer.txt"}));
}

TEST(OutputSet, FoldersJoinTheSet) {
  const fs::path d = freshDir("folder");
  {
    OutputSet outputs;
    AtomicDirectory dir(d / "report");
    writeFileAtomically(dir.staging() / "index.html", "x");
    dir.commit();
    EXPECT_FALSE(fs::exists(d / "report"));
    outputs.commit();
  }
  EXPECT_EQ(readAll(d / "report" / "index.html"), "x");
  {
    OutputSet outputs;
    AtomicDirectory dir(d / "report2");
    dir.commit();
  }  // not committed: the staging folder goes
  EXPECT_EQ(dirEntries(d), std::vector<std::string>{"report"});
}

TEST(OutputSet, SetsAreThreadLocal) {
  const fs::path d = freshDir("threads");
  OutputSet outputs;
  std::thread([&] { writeFileAtomically(d / "other_thread.txt", "T"); }).join();
  EXPECT_TRUE(fs::exists(d / "other_thread.txt"));  // no set on that thread: written at once
}

TEST(TemporaryPath, RemovedOnDestruction) {
  const fs::path d = freshDir("tmp");
  {
    TemporaryPath t(d / "x.tmp");
    std::ofstream(t.path()) << "x";
    EXPECT_TRUE(fs::exists(d / "x.tmp"));
  }
  EXPECT_TRUE(dirEntries(d).empty());
}

// A child process with the interrupt handler stages outputs, then signals itself: the
// watcher removes the temporaries and exits with 128 + signal.
namespace {
int interruptedChild(const fs::path& d, int sig, bool during_write) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    installInterruptHandler();
    try {
      OutputSet outputs;
      writeFileAtomically(d / "cloud.ply", std::string(4096, 'c'));
      AtomicDirectory dir(d / "folder");
      writeFileAtomically(dir.staging() / "f.txt", "f");
      if (during_write) {
        writeFileAtomically(d / "v.pgv", [&](std::ostream& out) {
          out << "partial";
          out.flush();
          ::kill(::getpid(), sig);  // process-directed: taken by the watcher thread
          for (;;) ::pause();
        });
      } else {
        ::kill(::getpid(), sig);
        for (;;) ::pause();
      }
    } catch (...) {
    }
    ::_exit(99);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

TEST(Interrupt, SigtermRemovesStagedOutputs) {
  const fs::path d = freshDir("sigterm");
  EXPECT_EQ(interruptedChild(d, SIGTERM, false), 128 + SIGTERM);
  EXPECT_TRUE(dirEntries(d).empty());
}

TEST(Interrupt, SigintDuringAWriteRemovesThePartialFile) {
  const fs::path d = freshDir("sigint");
  EXPECT_EQ(interruptedChild(d, SIGINT, true), 128 + SIGINT);
  EXPECT_TRUE(dirEntries(d).empty());
}
