#pragma once
// Private to the renderer: turns up to 16 Embree hits into output pixels.
#include <cstdint>

#include "probgrasp/core/rendered_view.hpp"
#include "renderer_rays.hpp"
#include "renderer_scene.hpp"

namespace probgrasp::geometry::detail {

/// A batch of traced pixels in structure-of-arrays form (one packet, or 16 single rays).
struct HitBatch {
  static constexpr int kMax = 16;
  int count = 0;
  alignas(64) int u[kMax];
  alignas(64) int v[kMax];
  alignas(64) std::uint32_t geom_id[kMax];  ///< RTC_INVALID_GEOMETRY_ID for a miss
  alignas(64) std::uint32_t prim_id[kMax];
  alignas(64) float t[kMax];          ///< Embree's float hit distance
  alignas(64) double dir_W[3][kMax];  ///< the double world direction of each ray
};

/// Raw pointers into the output images (the compiler cannot keep std::vector's data
/// pointers in registers across stores through RenderedView&).
struct OutputPixels {
  int width;
  float* depth;
  float* normal;  ///< 3 floats per pixel
  std::int32_t* object_id;
  std::int32_t* material;
  float* incidence;
  explicit OutputPixels(RenderedView& v)
      : width(v.depth.width()),
        depth(v.depth.data()),
        normal(v.normal_C.data()->data()),
        object_id(v.object_id.data()),
        material(v.material.data()),
        incidence(v.incidence_rad.data()) {}
};

/// Writes every channel of every pixel of the batch (so output buffers can be reused):
/// depth as the double-precision intersection of the ray with the hit triangle's plane,
/// normal, ids, incidence; misses and hits beyond max_depth get the miss values.
void shadeBatch(const SceneData& s, const FrameRays& f, const HitBatch& h, const OutputPixels& out);

}  // namespace probgrasp::geometry::detail
