// 16-bit depth PNGs through OpenCV imgcodecs.
#include "probgrasp/io/depth_png.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::io {
namespace {
const char* depthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit unsigned";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit unsigned";
    case CV_16S:
      return "16-bit signed";
    case CV_32F:
      return "32-bit float";
    default:
      return "unsupported";
  }
}

std::uint32_t bigEndian32(const unsigned char* b) {
  return (std::uint32_t(b[0]) << 24) | (std::uint32_t(b[1]) << 16) | (std::uint32_t(b[2]) << 8) | std::uint32_t(b[3]);
}

// The sizes the PNG header (IHDR) declares, checked before OpenCV allocates the image: the
// decoded bytes may exceed neither `memory_limit_bytes` nor what the file's compressed data
// can hold (deflate expands at most 1032:1, and the raw rows with their filter bytes are
// larger than the decoded image).
void checkDeclaredSize(const std::string& path, double memory_limit_bytes) {
  unsigned char head[26] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof head);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() < static_cast<std::streamsize>(sizeof head) || std::memcmp(head, kSignature, 8) != 0)
    throwDataError(path, "", "cannot decode image (not a PNG: no PNG signature)");
  if (std::memcmp(head + 12, "IHDR", 4) != 0) throwDataError(path, "IHDR", "cannot decode image (no IHDR chunk first)");
  const std::uint32_t width = bigEndian32(head + 16), height = bigEndian32(head + 20);
  const int bit_depth = head[24], colour = head[25];
  if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu)
    throwDataError(path, "IHDR",
                   "declared size " + std::to_string(width) + "x" + std::to_string(height) +
                       " pixels is invalid (1 .. 2^31-1 each)");
  // Only 16-bit grey is depth: anything else is refused before it is decoded (a colour
  // image could take long to decode only to be refused afterwards).
  if (colour != 0) {
    const int channels = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 0;
    throwDataError(path, "channels",
                   channels > 0 ? "expected a single-channel depth image, got " + std::to_string(channels) + " channels"
                                : "expected a single-channel depth image, got a palette (colour type " +
                                      std::to_string(colour) + ") image");
  }
  if (bit_depth != 16)
    throwDataError(path, "bit depth",
                   "expected 16-bit unsigned depth counts, got " + std::to_string(bit_depth) + "-bit unsigned");
  const double bytes = double(width) * double(height) * 2;
  const double file_bytes = static_cast<double>(std::filesystem::file_size(path));
  if (bytes > memory_limit_bytes)
    throwDataError(path, "IHDR",
                   "declared size " + std::to_string(width) + "x" + std::to_string(height) + " pixels needs " +
                       std::to_string(static_cast<long long>(bytes / (1 << 20))) + " MB, over the memory limit of " +
                       std::to_string(static_cast<long long>(memory_limit_bytes / (1 << 20))) + " MB");
  if (bytes > 1032.0 * file_bytes)
    throwDataError(path, "IHDR",
                   "declared size " + std::to_string(width) + "x" + std::to_string(height) +
                       " pixels cannot come from a file of " + std::to_string(static_cast<long long>(file_bytes)) +
                       " bytes (truncated or corrupt)");
}
}  // namespace

DepthImage readDepthPng(const std::string& path, double depth_unit_m, int expected_width, int expected_height,
                        double memory_limit_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throwDataError(path, "", "depth image not found");
  if (!(depth_unit_m > 0) || !std::isfinite(depth_unit_m))
    throwDataError(path, "depth_unit_m", "must be positive, got " + std::to_string(depth_unit_m));
  checkDeclaredSize(path, memory_limit_bytes);
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throwDataError(path, "", std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throwDataError(path, "", "cannot decode image (corrupt or not a PNG)");
  if (m.channels() != 1)
    throwDataError(path, "channels",
                   "expected a single-channel depth image, got " + std::to_string(m.channels()) + " channels");
  if (m.depth() != CV_16U)
    throwDataError(path, "bit depth",
                   std::string("expected 16-bit unsigned depth counts, got ") + depthName(m.depth()));
  if ((expected_width > 0 && m.cols != expected_width) || (expected_height > 0 && m.rows != expected_height))
    throwDataError(path, "size",
                   std::to_string(m.cols) + "x" + std::to_string(m.rows) + " pixels, expected " +
                       std::to_string(expected_width > 0 ? expected_width : m.cols) + "x" +
                       std::to_string(expected_height > 0 ? expected_height : m.rows) + " (from the intrinsics)");
  DepthImage depth(m.cols, m.rows, 0.0f);
  for (int v = 0; v < m.rows; ++v) {
    const auto* src = m.ptr<std::uint16_t>(v);
    float* dst = depth.row(v);
    for (int u = 0; u < m.cols; ++u) dst[u] = static_cast<float>(static_cast<double>(src[u]) * depth_unit_m);
  }
  return depth;
}

size_t writeDepthPng(const DepthImage& depth, const std::string& path, double depth_unit_m) {
  if (!(depth_unit_m > 0) || !std::isfinite(depth_unit_m))
    throwDataError(path, "depth_unit_m", "must be positive, got " + std::to_string(depth_unit_m));
  if (depth.empty()) throwDataError(path, "", "empty depth image");
  cv::Mat m(depth.height(), depth.width(), CV_16UC1);
  size_t lost = 0;
  for (int v = 0; v < depth.height(); ++v) {
    const float* src = depth.row(v);
    auto* dst = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.width(); ++u) {
      const double z = src[u];
      if (!std::isfinite(z) || z <= 0) {
        dst[u] = 0;  // invalid stays invalid
        continue;
      }
      const double counts = std::round(z / depth_unit_m);
      if (counts < 1 || counts > 65535) {
        dst[u] = 0;
        ++lost;
      } else {
        dst[u] = static_cast<std::uint16_t>(counts);
      }
    }
  }
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".png", m, bytes, {cv::IMWRITE_PNG_COMPRESSION, 3}))
      throwDataError(path, "", "PNG encoding failed");
  } catch (const cv::Exception& e) {
    throwDataError(path, "", std::string("PNG encoding failed: ") + e.what());
  }
  writeFileAtomically(path, std::string(bytes.begin(), bytes.end()));
  return lost;
}

}  // namespace probgrasp::io
