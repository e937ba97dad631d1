#pragma once
// Mesh files through assimp: OBJ (polygon faces and groups are triangulated and merged),
// STL, PLY, DAE. Units are converted to metres by `scale_to_m` (ROBI CAD models are in
// millimetres: 0.001). Writes PLY for viewing.
#include <string>

#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::geometry {

/// Loads every mesh in the file (all groups / nodes with their node transforms), merged
/// into one triangle mesh, vertices multiplied by `scale_to_m`. Throws DataError naming
/// the file for a missing, unreadable or empty mesh.
TriangleMesh loadMesh(const std::string& path, double scale_to_m = 1.0);

/// Writes a triangle mesh as PLY (binary little-endian unless `ascii`), atomically. The
/// header's comment names `unit`, the unit of the vertex coordinates as stored (the
/// caller's: probgrasp meshes are metres; ROBI models are written in millimetres).
void writeMeshPly(const TriangleMesh& mesh, const std::string& path, bool ascii = false,
                  const std::string& unit = "metres");

}  // namespace probgrasp::geometry
