// Interrupt-safe temporaries (interrupt.hpp). Signals are taken synchronously by a
// watcher thread (sigwait) rather than in a handler, so the cleanup may lock, allocate
// and walk folders: the running work needs no polling and no async-signal-safe code.
#include "probgrasp/core/interrupt.hpp"

#include <csignal>
#include <cstdio>
#include <cstring>
#include <map>
#include <thread>
#include <utility>

#include <pthread.h>
#include <unistd.h>

#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<unsigned long, std::pair<fs::path, bool>> live;
  unsigned long next = 1;
};

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: the watcher may run during exit
  return *r;
}

std::recursive_mutex& commitMutex() {
  static auto* m = new std::recursive_mutex;
  return *m;
}

void removePath(const fs::path& p, bool directory) {
  std::error_code ignore;
  if (directory)
    fs::remove_all(p, ignore);
  else
    fs::remove(p, ignore);
}

const char* signalName(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "a signal";
  }
}

sigset_t interruptSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

[[noreturn]] void watch(sigset_t set) {
  int sig = 0;
  while (sigwait(&set, &sig) != 0) {
  }
  std::lock_guard<std::recursive_mutex> commit(commitMutex());  // let a commit in progress finish
  size_t removed = 0;
  {
    std::lock_guard<std::mutex> lock(registry().mutex);
    for (const auto& [id, entry] : registry().live) {
      removePath(entry.first, entry.second);
      ++removed;
    }
    registry().live.clear();
  }
  std::fprintf(stderr, "probgrasp: error: interrupted by %s; %zu temporary output%s removed, no partial output left\n",
               signalName(sig), removed, removed == 1 ? "" : "s");
  std::fflush(stderr);
  ::_exit(128 + sig);
}

}  // namespace

TemporaryPath::TemporaryPath(fs::path path, bool directory) : path_(std::move(path)), directory_(directory) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  id_ = registry().next++;
  registry().live.emplace(id_, std::make_pair(path_, directory_));
}

TemporaryPath::TemporaryPath(TemporaryPath&& other) noexcept
    : path_(std::move(other.path_)), directory_(other.directory_), id_(std::exchange(other.id_, 0)) {}

TemporaryPath& TemporaryPath::operator=(TemporaryPath&& other) noexcept {
  if (this != &other) {
    release();
    path_ = std::move(other.path_);
    directory_ = other.directory_;
    id_ = std::exchange(other.id_, 0);
  }
  return *this;
}

TemporaryPath::~TemporaryPath() { release(); }

void TemporaryPath::release() {
  if (!id_) return;
  removePath(path_, directory_);
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().live.erase(id_);
  id_ = 0;
}

void TemporaryPath::renameTo(const fs::path& target) {
  auto commit = lockAgainstInterrupt();
  std::error_code ec;
  if (directory_ && fs::exists(target)) {
    fs::remove_all(target, ec);
    if (ec) throwDataError(target.string(), "", "cannot replace existing folder: " + ec.message());
  }
  fs::rename(path_, target, ec);
  if (ec) throwDataError(target.string(), "", "cannot rename temporary into place: " + ec.message());
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().live.erase(id_);
  id_ = 0;
}

void installInterruptHandler() {
  static std::once_flag once;
  std::call_once(once, [] {
    // sigwait only sees signals that are not ignored: a shell starts background jobs with
    // SIGINT ignored, so take INT and TERM back (a SIGHUP ignored by nohup stays ignored).
    for (int sig : {SIGINT, SIGTERM}) std::signal(sig, SIG_DFL);
    sigset_t set = interruptSignals();
    struct sigaction hup {};
    if (sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler == SIG_IGN) sigdelset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);  // inherited by every thread started later
    std::thread(watch, set).detach();
  });
}

std::unique_lock<std::recursive_mutex> lockAgainstInterrupt() {
  return std::unique_lock<std::recursive_mutex>(commitMutex());
}

}  // namespace probgrasp
