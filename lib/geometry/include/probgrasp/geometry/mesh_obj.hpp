#pragma once
// Triangle meshes as Wavefront OBJ through assimp's exporter ("objnomtl": no .mtl file),
// for tools that read OBJ but not PLY (`fuse --out-mesh M.obj`). Written atomically.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::geometry {

/// Vertices [m] (`v`), per-vertex normals (`vn`, when `normals` has one per vertex) and
/// triangles (`f`, counter-clockwise as in the mesh). Throws DataError naming `path` when
/// assimp cannot export or the file cannot be written.
void writeMeshObj(const TriangleMesh& mesh, const std::string& path, const std::vector<Eigen::Vector3f>& normals = {});

}  // namespace probgrasp::geometry
