#include "probgrasp/core/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <system_error>

#include <unistd.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/output_set.hpp"

namespace fs = std::filesystem;

namespace probgrasp {
namespace {

fs::path temporarySibling(const fs::path& path) {
  // pid + a counter keep concurrent writers (parallel tests, --jobs) apart.
  static std::atomic<unsigned> counter{0};
  const std::string suffix = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / (path.filename().string() + suffix);
}

}  // namespace

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write, bool binary) {
  if (path.empty()) throwUsageError("output", "empty output path");
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent)) throwDataError(path.string(), "", "output folder does not exist");
  TemporaryPath tmp(temporarySibling(path));  // removed on every exit path, also an interrupt
  {
    std::ofstream out(tmp.path(), binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throwDataError(path.string(), "", "cannot open for writing: " + std::string(std::strerror(errno)));
    write(out);
    out.flush();
    if (!out) throwDataError(path.string(), "", "write failed (disk full?)");
    out.close();
    if (!out) throwDataError(path.string(), "", "write failed on close (disk full?)");
  }
  if (OutputSet* set = OutputSet::current())
    set->stage(path, std::move(tmp));  // renamed with the command's other outputs
  else
    tmp.renameTo(path);
}

void writeFileAtomically(const fs::path& path, const std::string& contents) {
  writeFileAtomically(
      path, [&](std::ostream& out) { out.write(contents.data(), static_cast<std::streamsize>(contents.size())); });
}

AtomicDirectory::AtomicDirectory(fs::path target, bool overwrite) : target_(std::move(target)), overwrite_(overwrite) {
  if (target_.empty()) throwUsageError("AtomicDirectory::target", "empty output folder");
  if (target_.filename().empty()) target_ = target_.parent_path();
  if (fs::exists(target_) && !fs::is_directory(target_))
    throwDataError(target_.string(), "", "exists and is not a folder");
  if (fs::is_directory(target_) && !fs::is_empty(target_) && !overwrite_)
    throwUsageError("AtomicDirectory::overwrite",
                    "'" + target_.string() + "' exists and is not empty, and replacing it was not allowed");
  const fs::path parent = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throwDataError(parent.string(), "", "cannot create folder: " + ec.message());
  staging_tmp_ = TemporaryPath(temporarySibling(target_), /*directory=*/true);
  staging_ = staging_tmp_.path();
  fs::create_directories(staging_, ec);
  if (ec) throwDataError(staging_.string(), "", "cannot create staging folder: " + ec.message());
}

AtomicDirectory::~AtomicDirectory() = default;  // staging_tmp_ removes an uncommitted folder

void AtomicDirectory::commit() {
  if (committed_) return;
  committed_ = true;
  if (OutputSet* set = OutputSet::current())
    set->stage(target_, std::move(staging_tmp_));
  else
    staging_tmp_.renameTo(target_);
}

}  // namespace probgrasp
