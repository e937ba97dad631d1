#pragma once
// Shared by the libFuzzer harnesses (fuzz/README.md): the input as a file (most readers
// take paths, as the CLI does), and the contract every reader must keep on garbage: return
// or throw (the CLI turns exceptions into "error: FILE: FIELD: ..." and exit 1). A signal,
// a sanitizer report, a leak or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include <unistd.h>

namespace probgrasp::fuzz {

/// The bytes in a per-process file with `extension` (readers choose formats by it).
inline std::string asFile(const std::uint8_t* data, size_t size, const std::string& extension) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("probgrasp-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / ("input" + extension);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

/// The whole file's bytes. Harnesses restore fixture files from these rather than with
/// std::filesystem::copy_file: libFuzzer's -timeout alarm (SIGALRM every second) interrupts
/// its sendfile, and libstdc++ then throws EINTR instead of retrying; stream reads and
/// writes retry.
inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string asText(const std::uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs a reader; any exception is an accepted rejection of bad input.
inline void rejectOrRead(const std::function<void()>& read) {
  try {
    read();
  } catch (const std::exception&) {
  }
}

}  // namespace probgrasp::fuzz
