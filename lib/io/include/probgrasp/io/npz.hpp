#pragma once
// NumPy's .npz archives (numpy.load reads them): a zip (libzip, entries stored without
// compression) of .npy members in the documented NPY format 1.0 (magic "\x93NUMPY", version,
// header length, a Python dict literal {'descr', 'fortran_order', 'shape'} padded to 64
// bytes, then the raw little-endian data in C order).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace probgrasp::io {

/// One member: `name` (without .npy), element type as NumPy's descr ("<f4", "<f8", "<i4",
/// "<u1" ...), shape, and the bytes in C order (size = product(shape) * element size).
struct NpyArray {
  std::string name;
  std::string descr;
  std::vector<std::int64_t> shape;
  const void* data = nullptr;
  size_t bytes = 0;
};

/// The NPY 1.0 header for an array (magic .. padding), total length a multiple of 64.
std::string npyHeader(const std::string& descr, const std::vector<std::int64_t>& shape);

/// Writes the archive atomically (temporary sibling + rename). Throws UsageError for an
/// array whose byte count does not match its shape and descr, DataError naming the file
/// when it cannot be written.
void writeNpz(const std::filesystem::path& path, const std::vector<NpyArray>& arrays);

}  // namespace probgrasp::io
