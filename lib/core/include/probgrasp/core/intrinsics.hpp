#pragma once
// Pinhole camera intrinsics of a depth image, with the unit of its stored depth counts.
#include <string>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace probgrasp {

struct Intrinsics {
  int width = 0;                ///< pixels
  int height = 0;               ///< pixels
  double fx = 0, fy = 0;        ///< focal lengths [px]
  double cx = 0, cy = 0;        ///< principal point [px]; pixel (u, v) has its centre at (u, v)
  double depth_unit_m = 0.001;  ///< metres per stored depth count (ROBI Ensenso: 3.125e-5)

  /// Throws DataError naming `source` and the field when a value is zero, negative,
  /// not finite, or the principal point lies far outside the image.
  void validate(const std::string& source) const;
  Eigen::Matrix3d K() const;
  bool operator==(const Intrinsics& o) const;
};

nlohmann::json toJson(const Intrinsics& k);
/// Reads {width, height, fx, fy, cx, cy[, depth_unit_m]} and validates it.
Intrinsics intrinsicsFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace probgrasp
