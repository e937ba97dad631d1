#pragma once
// Temporary outputs never outlive the process, also when it is interrupted (CLI.md: no
// partial output). Every temporary file or staging folder is a TemporaryPath: registered
// while it exists, removed by its destructor (an exception on the way) or, on SIGINT /
// SIGTERM / SIGHUP, by the watcher thread of installInterruptHandler().
#include <filesystem>
#include <mutex>

namespace probgrasp {

class TemporaryPath {
 public:
  TemporaryPath() = default;
  /// Registers `path` (a file, or a folder with `directory`) before it is created.
  explicit TemporaryPath(std::filesystem::path path, bool directory = false);
  TemporaryPath(TemporaryPath&& other) noexcept;
  TemporaryPath& operator=(TemporaryPath&& other) noexcept;
  TemporaryPath(const TemporaryPath&) = delete;
  TemporaryPath& operator=(const TemporaryPath&) = delete;
  /// Removes the path (if still there) and unregisters it.
  ~TemporaryPath();

  const std::filesystem::path& path() const { return path_; }
  bool directory() const { return directory_; }
  /// Renames the temporary onto `target` (a folder target is replaced) under the
  /// interrupt lock, then forgets it. Throws DataError naming `target`.
  void renameTo(const std::filesystem::path& target);

 private:
  void release();
  std::filesystem::path path_;
  bool directory_ = false;
  unsigned long id_ = 0;  // 0: nothing registered
};

/// For main(), before any other thread starts: blocks SIGINT, SIGTERM and SIGHUP in every
/// thread and waits for them on one watcher thread, which removes every registered
/// temporary, prints "probgrasp: error: interrupted by SIGxxx ..." on stderr and exits
/// with 128 + the signal number (130 for SIGINT, 143 for SIGTERM). Idempotent.
void installInterruptHandler();

/// Held while outputs are renamed into place: an interrupt waits for a commit in progress,
/// so it leaves all or none of the files of an OutputSet.
std::unique_lock<std::recursive_mutex> lockAgainstInterrupt();

}  // namespace probgrasp
