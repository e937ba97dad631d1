#pragma once
// What the ray-casting renderer returns for one camera view (exact, noise-free). The
// sensor models in lib/sensor turn it into a noisy DepthImage.
#include <cstdint>

#include "probgrasp/core/image.hpp"

namespace probgrasp {

struct RenderedView {
  DepthImage depth;               ///< exact z depth [m], 0 where the ray hits nothing
  NormalImage normal_C;           ///< unit surface normal in the camera frame, facing the camera
  Image<std::int32_t> object_id;  ///< ObjectInstance::id of the hit, -1 for fixtures, 0 for none
  Image<float> incidence_rad;     ///< angle between the ray and the surface normal [rad]
  Image<std::int32_t> material;   ///< material class index of the hit (-1 for none)
};

}  // namespace probgrasp
