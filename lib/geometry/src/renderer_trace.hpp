#pragma once
// Private to the renderer: traces and shades image rows [v0, v1) in one ray mode.
#include "probgrasp/core/rendered_view.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "renderer_rays.hpp"
#include "renderer_scene.hpp"

namespace probgrasp::geometry::detail {

/// Rows [v0, v1); (v1 - v0) is a multiple of every packet height except at the image
/// bottom, where the missing rows of a tile are masked out.
void traceRows(const SceneData& s, const FrameRays& f, Renderer::RayMode mode, int v0, int v1, RenderedView& out);

}  // namespace probgrasp::geometry::detail
