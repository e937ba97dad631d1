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
  /// Per geometry (Embree geomID) its triangles' planes, indexed by primID. Kept as one
  /// vector per geometry (so that building allocates as it always did: one 3 MB block
  /// instead made repeated builds 30 % slower through page faults), reached through a
  /// flat pointer table, so a hit costs one dependent load for the plane's address.
  std::vector<std::vector<Plane>> plane_store;
  std::vector<const Plane*> planes;     ///< planes[geomID][primID]
  std::vector<std::int32_t> object_id;  ///< indexed by Embree geomID
  std::vector<std::int32_t> material;   ///< indexed by Embree geomID
};

}  // namespace probgrasp::geometry::detail
