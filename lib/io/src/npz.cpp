#include "probgrasp/io/npz.hpp"

#include <zip.h>

#include <cstdlib>
#include <memory>
#include <random>

#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp::io {
namespace {

size_t elementSize(const std::string& descr, const std::string& name) {
  if (descr.size() < 3 || (descr[0] != '<' && descr[0] != '|'))
    throwUsageError("npz: " + name + ": descr", "'" + descr + "' is not a little-endian NumPy type such as <f4");
  const int n = std::atoi(descr.c_str() + 2);
  if (n <= 0) throwUsageError("npz: " + name + ": descr", "'" + descr + "' has no element size");
  return static_cast<size_t>(n);
}

std::string shapeText(const std::vector<std::int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i)
    s += std::to_string(shape[i]) + (shape.size() == 1 || i + 1 < shape.size() ? "," : "");
  return s + ")";
}

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};

}  // namespace

std::string npyHeader(const std::string& descr, const std::vector<std::int64_t>& shape) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shapeText(shape) + ", }";
  // magic (6) + version (2) + header length (2) + dict + '\n', padded with spaces to 64.
  const size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  const auto len = static_cast<std::uint16_t>(dict.size());
  h += static_cast<char>(len & 0xff);
  h += static_cast<char>(len >> 8);
  return h + dict;
}

void writeNpz(const fs::path& path, const std::vector<NpyArray>& arrays) {
  // Each member (NPY header + data) must stay alive until zip_close reads it.
  std::vector<std::string> members;
  members.reserve(arrays.size());
  for (const NpyArray& a : arrays) {
    std::int64_t count = 1;
    for (const std::int64_t d : a.shape) {
      if (d < 0) throwUsageError("npz: " + a.name + ": shape", "negative dimension");
      count *= d;
    }
    if (static_cast<size_t>(count) * elementSize(a.descr, a.name) != a.bytes)
      throwUsageError("npz: " + a.name, "byte count does not match shape and descr");
    members.push_back(npyHeader(a.descr, a.shape));
    members.back().append(static_cast<const char*>(a.data), a.bytes);
  }
  std::error_code ec;
  const fs::path tmp = path.string() + ".tmp" + std::to_string(std::random_device{}());
  int err = 0;
  std::unique_ptr<zip_t, ZipCloser> z(zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err));
  if (!z) throwDataError(path.string(), "", "cannot create the archive (libzip error " + std::to_string(err) + ")");
  auto fail = [&](const std::string& what) {
    const std::string msg = zip_strerror(z.get());
    z.reset();
    fs::remove(tmp, ec);
    throwDataError(path.string(), what, msg);
  };
  for (size_t i = 0; i < arrays.size(); ++i) {
    zip_source_t* src = zip_source_buffer(z.get(), members[i].data(), members[i].size(), 0);
    if (!src) fail(arrays[i].name);
    const zip_int64_t idx = zip_file_add(z.get(), (arrays[i].name + ".npy").c_str(), src, ZIP_FL_ENC_UTF_8);
    if (idx < 0) {
      zip_source_free(src);
      fail(arrays[i].name);
    }
    // Stored: numpy.load reads both; no compression keeps the writer fast and simple.
    zip_set_file_compression(z.get(), static_cast<zip_uint64_t>(idx), ZIP_CM_STORE, 0);
  }
  if (zip_close(z.get()) != 0) fail("");
  z.release();
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throwDataError(path.string(), "", "cannot rename the archive into place");
  }
}

}  // namespace probgrasp::io
