#pragma once
// 16-bit depth PNGs <-> metres, through OpenCV. Errors name the file.
#include <string>

#include "probgrasp/core/image.hpp"

namespace probgrasp::io {

/// Reads a 16-bit single-channel PNG, multiplies counts by `depth_unit_m`; 0 stays invalid.
/// Throws DataError for a missing, corrupt, 8-bit or multi-channel file, or when
/// `expected_width/height` (if > 0) do not match, and, before decoding, when the size the PNG
/// header declares would decode to more than `memory_limit_bytes` or more than the file's
/// compressed data can hold.
constexpr double kDepthPngMemoryLimitBytes = 1024.0 * (1 << 20);
DepthImage readDepthPng(const std::string& path, double depth_unit_m, int expected_width = 0, int expected_height = 0,
                        double memory_limit_bytes = kDepthPngMemoryLimitBytes);

/// Writes metres as 16-bit counts of `depth_unit_m` (rounded; values beyond 65535 counts
/// become 0 = invalid, and are counted in the return value).
size_t writeDepthPng(const DepthImage& depth, const std::string& path, double depth_unit_m);

}  // namespace probgrasp::io
