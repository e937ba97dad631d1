#include "probgrasp/core/intrinsics.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp {

void Intrinsics::validate(const std::string& source) const {
  auto positive = [&](double value, const char* field) {
    if (!std::isfinite(value) || value <= 0)
      throwDataError(source, field, "must be a positive finite number, got " + std::to_string(value));
  };
  if (width <= 0) throwDataError(source, "width", "must be positive, got " + std::to_string(width));
  if (height <= 0) throwDataError(source, "height", "must be positive, got " + std::to_string(height));
  positive(fx, "fx");
  positive(fy, "fy");
  positive(depth_unit_m, "depth_unit_m");
  // A principal point may sit off-centre, but not outside a generous margin of the image.
  if (!std::isfinite(cx) || cx < -width || cx > 2.0 * width)
    throwDataError(source, "cx", "principal point outside the image: " + std::to_string(cx));
  if (!std::isfinite(cy) || cy < -height || cy > 2.0 * height)
    throwDataError(source, "cy", "principal point outside the image: " + std::to_string(cy));
}

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool Intrinsics::operator==(const Intrinsics& o) const {
  return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx && cy == o.cy &&
         depth_unit_m == o.depth_unit_m;
}

nlohmann::json toJson(const Intrinsics& k) {
  return {{"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"depth_unit_m", k.depth_unit_m}};
}

Intrinsics intrinsicsFromJson(const nlohmann::json& j, const std::string& source) {
  Intrinsics k;
  auto number = [&](const char* field) -> double {
    if (!j.contains(field)) throwDataError(source, field, "missing");
    if (!j.at(field).is_number()) throwDataError(source, field, "must be a number");
    return j.at(field).get<double>();
  };
  k.width = static_cast<int>(number("width"));
  k.height = static_cast<int>(number("height"));
  k.fx = number("fx");
  k.fy = number("fy");
  k.cx = number("cx");
  k.cy = number("cy");
  if (j.contains("depth_unit_m")) k.depth_unit_m = number("depth_unit_m");
  k.validate(source);
  return k;
}

}  // namespace probgrasp
