#include "probgrasp/core/intrinsics.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp {
namespace {
/// The largest image side accepted [px]: above every depth sensor's (4096 px), small enough
/// that a typo's image (100000 px) is refused before a buffer for it is allocated.
constexpr int kMaxSidePx = 16384;
}  // namespace

void Intrinsics::validate(const std::string& source) const {
  auto positive = [&](double value, const char* field) {
    if (!std::isfinite(value) || value <= 0)
      throwDataError(source, field, "must be a positive finite number, got " + std::to_string(value));
  };
  // An image larger than any depth sensor's is refused before anyone allocates it.
  if (width <= 0 || width > kMaxSidePx)
    throwDataError(source, "width", fmt::format("must be in [1, {}] pixels, got {}", kMaxSidePx, width));
  if (height <= 0 || height > kMaxSidePx)
    throwDataError(source, "height", fmt::format("must be in [1, {}] pixels, got {}", kMaxSidePx, height));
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
  // Checked before the cast: a fractional width is not truncated, and 4e9 is reported as
  // given (an int cast would print -2147483648).
  auto side = [&](const char* field) -> int {
    const double v = number(field);
    if (!std::isfinite(v) || v != std::floor(v))
      throwDataError(source, field, "must be a whole number of pixels, got " + fmt::format("{}", v));
    if (v <= 0 || v > kMaxSidePx)
      throwDataError(source, field, fmt::format("must be in [1, {}] pixels, got {:.0f}", kMaxSidePx, v));
    return static_cast<int>(v);
  };
  k.width = side("width");
  k.height = side("height");
  k.fx = number("fx");
  k.fy = number("fy");
  k.cx = number("cx");
  k.cy = number("cy");
  if (j.contains("depth_unit_m")) k.depth_unit_m = number("depth_unit_m");
  k.validate(source);
  return k;
}

}  // namespace probgrasp
