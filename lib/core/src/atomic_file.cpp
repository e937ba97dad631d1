#include "probgrasp/core/atomic_file.hpp"

#include <atomic>
#include <fstream>
#include <random>
#include <system_error>

#include <unistd.h>

#include "probgrasp/core/error.hpp"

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
  const fs::path tmp = temporarySibling(path);
  try {
    {
      std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
      if (!out) throwDataError(path.string(), "", "cannot open for writing");
      write(out);
      out.flush();
      if (!out) throwDataError(path.string(), "", "write failed (disk full?)");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throwDataError(path.string(), "", "cannot rename temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw;
  }
}

void writeFileAtomically(const fs::path& path, const std::string& contents) {
  writeFileAtomically(
      path, [&](std::ostream& out) { out.write(contents.data(), static_cast<std::streamsize>(contents.size())); });
}

AtomicDirectory::AtomicDirectory(fs::path target, bool overwrite) : target_(std::move(target)), overwrite_(overwrite) {
  if (target_.empty()) throwUsageError("--out", "empty output folder");
  if (target_.filename().empty()) target_ = target_.parent_path();
  if (fs::exists(target_) && !fs::is_directory(target_))
    throwDataError(target_.string(), "", "exists and is not a folder");
  if (fs::is_directory(target_) && !fs::is_empty(target_) && !overwrite_)
    throwUsageError(target_.string(), "output folder exists and is not empty (use --overwrite)");
  const fs::path parent = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throwDataError(parent.string(), "", "cannot create folder: " + ec.message());
  staging_ = temporarySibling(target_);
  fs::create_directories(staging_, ec);
  if (ec) throwDataError(staging_.string(), "", "cannot create staging folder: " + ec.message());
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ignore;
    fs::remove_all(staging_, ignore);
  }
}

void AtomicDirectory::commit() {
  std::error_code ec;
  if (fs::exists(target_)) fs::remove_all(target_, ec);
  if (ec) throwDataError(target_.string(), "", "cannot replace existing folder: " + ec.message());
  fs::rename(staging_, target_, ec);
  if (ec) throwDataError(target_.string(), "", "cannot move staging folder into place: " + ec.message());
  committed_ = true;
}

}  // namespace probgrasp
