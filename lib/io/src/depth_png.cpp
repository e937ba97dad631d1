// 16-bit depth PNGs through OpenCV imgcodecs.
#include "probgrasp/io/depth_png.hpp"

#include <cmath>
#include <filesystem>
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
}  // namespace

DepthImage readDepthPng(const std::string& path, double depth_unit_m, int expected_width, int expected_height) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throwDataError(path, "", "depth image not found");
  if (!(depth_unit_m > 0) || !std::isfinite(depth_unit_m))
    throwDataError(path, "depth_unit_m", "must be positive, got " + std::to_string(depth_unit_m));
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
