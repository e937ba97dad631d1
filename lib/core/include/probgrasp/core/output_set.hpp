#pragma once
// All outputs of one command committed together (CLI.md: no partial output). While an
// OutputSet is open on a thread, writeFileAtomically and AtomicDirectory::commit on that
// thread (and so every writer of the library: volumes, clouds, meshes, JSON, report
// folders) only produce their temporaries; commit() renames all of them into place after
// every one was written. A failure before commit (a later output unwritable, disk full)
// unwinds the set, whose destructor removes every temporary: none of the command's
// outputs appears. An interrupt removes them too (interrupt.hpp).
//
//   OutputSet outputs;
//   writeSurfacePly(cloud_path, ...);   // staged
//   saveVolume(volume, volume_path);    // staged; throws -> the cloud's temporary is removed
//   outputs.commit();                   // both appear
#include <filesystem>
#include <utility>
#include <vector>

#include "probgrasp/core/interrupt.hpp"

namespace probgrasp {

class OutputSet {
 public:
  OutputSet();  ///< becomes this thread's current set (sets nest: the innermost is current)
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Renames every staged temporary onto its target, in staging order, under the
  /// interrupt lock (a nested set hands them to the enclosing set instead). Throws
  /// DataError naming a target that cannot be renamed.
  void commit();
  size_t size() const { return staged_.size(); }

  /// The set of this thread (null when none is open: writers rename at once).
  static OutputSet* current();
  /// Called by the atomic writers: adopts the written temporary of `target`. Throws
  /// UsageError when the set already has an output at `target` (one file given for two
  /// outputs); the temporary is then removed.
  void stage(const std::filesystem::path& target, TemporaryPath temporary);

 private:
  std::vector<std::pair<std::filesystem::path, TemporaryPath>> staged_;
  OutputSet* previous_ = nullptr;
  bool committed_ = false;
};

}  // namespace probgrasp
