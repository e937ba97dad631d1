#pragma once
// Calibration targets: spec parsing, model points and detection in an image.
//   chessboard:COLSxROWS:SQUARE_M          inner corners, e.g. chessboard:9x6:0.0236
//   circles:COLSxROWS:SPACING_M            symmetric circle grid
//   acircles:COLSxROWS:SPACING_M           asymmetric grid (OpenCV layout: point (c, r) at
//                                          ((2c + r % 2) * s, r * s); s = half the row pitch)
//   mcircles:COLSxROWS:SPACING_M           "modified circle grid" with one enlarged origin dot
//                                          (ROS-Industrial industrial_calibration targets)
//   charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICT]  ChArUco board, COLSxROWS squares,
//                                          DICT an OpenCV name (default DICT_5X5_100)
// Target frame: origin at the first model point, x along a row, z = x cross y.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "probgrasp/core/image.hpp"

namespace probgrasp::calib {

enum class TargetType { Chessboard, Circles, AsymmetricCircles, ModifiedCircles, Charuco };

struct TargetSpec {
  TargetType type = TargetType::Chessboard;
  int cols = 0;            ///< points (squares for ChArUco) along x
  int rows = 0;            ///< points (squares for ChArUco) along y
  double spacing_m = 0;    ///< corner / dot pitch [m] (square side for ChArUco)
  double marker_m = 0;     ///< ChArUco marker side [m]
  std::string dictionary;  ///< ChArUco dictionary name
  std::string text;        ///< the spec as given
};

/// Parses a spec (see above); throws UsageError naming `option` on a bad one.
TargetSpec parseTargetSpec(const std::string& text, const std::string& option = "target");

/// Model points in the target frame [m], index k = j * nx + i (the order detections use).
std::vector<Eigen::Vector3d> targetPoints(const TargetSpec& spec);

/// One detection: image points [px] and the matching model points [m].
struct TargetDetection {
  std::vector<Eigen::Vector2d> image_points;
  std::vector<Eigen::Vector3d> object_points;
};

/// Whether this build can detect the target type (ChArUco needs OpenCV's aruco module).
bool targetTypeAvailable(TargetType type);

using GrayImage = Image<std::uint8_t>;

/// Finds the target; nullopt when it is not (fully) visible. Mod. circle grids are
/// ordered so that the enlarged dot is the origin and z points towards the camera.
std::optional<TargetDetection> detectTarget(const TargetSpec& spec, const GrayImage& gray);

/// Reads an image file as 8-bit grey; throws DataError naming the file.
GrayImage readGrayImage(const std::string& path);

}  // namespace probgrasp::calib
