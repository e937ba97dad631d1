#pragma once
// Reading hand-eye inputs: the DIR of CLI.md (a cal_data.yaml list of image/pose pairs,
// or images each with a same-stem pose file), pose files, and camera intrinsics YAML.
#include <string>
#include <vector>

#include "probgrasp/calib/handeye.hpp"
#include "probgrasp/calib/target.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"

namespace probgrasp::calib {

struct CalibrationPair {
  std::string image;  ///< path
  std::string pose;   ///< path of the robot pose (T_B_E) file
};

/// DIR/cal_data.yaml (`data: [{pose: P, image: I}, ...]`, paths relative to DIR) when it
/// exists, else every *.png/*.jpg/*.bmp with a pose file STEM.yaml|STEM.txt|STEM.pose.txt.
/// Sorted as listed (cal_data) or by name. Throws DataError for a missing file.
std::vector<CalibrationPair> listCalibrationPairs(const std::string& dir);

/// A pose file: YAML map {x,y,z,qx,qy,qz,qw} or {x,y,z,rx,ry,rz} (axis-angle [rad]) or
/// {matrix: 4x4}; or text with 16 numbers (4x4 row-major), 7 (x y z qx qy qz qw) or
/// 6 (x y z rx ry rz). Units: metres, radians.
Transform readPoseFile(const std::string& path);

struct CameraCalibration {
  Intrinsics k;                    ///< width/height 0 when the file omits them
  std::vector<double> distortion;  ///< OpenCV order k1 k2 p1 p2 [k3 ...]; empty = none
};

/// YAML with fx fy cx cy [width height] [distortion: [...]] at the top level or under
/// `intrinsics:` (so an industrial_calibration cal_data.yaml works as is).
CameraCalibration readCameraIntrinsics(const std::string& path);

struct HandEyeRunResult {
  HandEyeResult result;
  std::vector<std::string> rejected;  ///< images where the target was not found
};

/// The whole `probgrasp handeye` pipeline: list, detect, undistort, calibrate.
HandEyeRunResult calibrateHandEyeFromDirectory(const std::string& dir, const TargetSpec& target,
                                               const CameraCalibration& camera, const HandEyeParams& params);

}  // namespace probgrasp::calib
