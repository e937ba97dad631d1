#pragma once
// One depth measurement with its camera pose.
#include <optional>
#include <string>

#include "probgrasp/core/image.hpp"
#include "probgrasp/core/transform.hpp"

namespace probgrasp {

struct DepthFrame {
  int index = 0;                            ///< position in its sequence
  double timestamp_s = 0;                   ///< sequence time [s]
  DepthImage depth;                         ///< metres along the optical axis, 0 = invalid
  Transform T_W_C = Transform::Identity();  ///< camera in world
  std::optional<ColorImage> colour;         ///< registered to depth when present
  std::optional<InfraredImage> infrared;
  std::string source;  ///< file or topic the frame came from (for error messages)
};

}  // namespace probgrasp
