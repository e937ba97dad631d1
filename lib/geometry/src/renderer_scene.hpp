#pragma once
// Private to the renderer: the built Embree scene and what shading needs per triangle.
#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

namespace probgrasp::geometry::detail {

/// Per-triangle plane in world coordinates (double): unit normal n and offset n . x = d.
/// 32 B, so one plane never straddles two cache lines.
struct alignas(32) Plane {
  double n[3];
  double d;
};

struct SceneData {
  RTCScene scene = nullptr;
  /// All triangles' planes, geometry after geometry: triangle (geomID, primID) is
  /// planes[first_plane[geomID] + primID]. One flat array instead of one per geometry,
  /// so a hit costs one dependent load, not two.
  std::vector<Plane> planes;
  std::vector<std::uint32_t> first_plane;  ///< indexed by Embree geomID
  std::vector<std::int32_t> object_id;     ///< indexed by Embree geomID
  std::vector<std::int32_t> material;      ///< indexed by Embree geomID
};

}  // namespace probgrasp::geometry::detail
