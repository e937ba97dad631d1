#pragma once
// A triangle mesh of the TSDF zero level set for viewing and neighbourhood queries:
// VTK's vtkFlyingEdges3D (marching cubes) on the allocated blocks made dense. Cubes with a
// corner that is not measured (unknown, free, or below the variant's extraction threshold)
// produce no triangles, so the mesh never closes over unknown space.
#include <vector>

#include "probgrasp/core/triangle_mesh.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::fusion {

struct MeshResult {
  TriangleMesh mesh;                     ///< world [m], counter-clockwise seen from outside (mu > 0)
  std::vector<Eigen::Vector3f> normals;  ///< unit TSDF gradient per vertex
};

/// Uses the thresholds of params.variant (ExtractionParams::apply_threshold as in
/// extractSurface). Throws DataError when the dense copy would exceed params.memory_limit_bytes.
MeshResult extractMesh(const TsdfVolume& vol, const FusionParams& params, const ExtractionParams& p);

}  // namespace probgrasp::fusion
