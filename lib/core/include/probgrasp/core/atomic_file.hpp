#pragma once
// Atomic outputs: write to a temporary sibling, then rename over the target, so a failed
// or interrupted run never leaves a partial result file or folder (CLI.md).
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

#include "probgrasp/core/interrupt.hpp"

namespace probgrasp {

/// Calls `write` with a stream on a temporary file next to `path`, flushes, checks the
/// stream and renames it to `path` (inside an open OutputSet: stages it for the set's
/// commit, output_set.hpp). On any failure (exception or bad stream) the temporary is
/// removed and a DataError naming `path` is thrown; an interrupt removes it too.
void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                         bool binary = true);
void writeFileAtomically(const std::filesystem::path& path, const std::string& contents);

/// A folder built under a temporary name and renamed into place by commit() (inside an
/// open OutputSet: at the set's commit); removed in the destructor when commit() was not
/// reached, and on an interrupt. Refuses an existing non-empty target
/// unless `overwrite`.
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target, bool overwrite = false);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;
  /// Where to write the contents now.
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  TemporaryPath staging_tmp_;
  bool overwrite_ = false;
  bool committed_ = false;
};

}  // namespace probgrasp
