#pragma once
// Output formats of the fusion results: surface point clouds as PLY with
// `x y z nx ny nz sigma weight` (MeshLab / CloudCompare show sigma and weight as scalar
// fields), and triangle meshes as PLY. Writes are atomic; reading checks the header.
#include <filesystem>
#include <string>
#include <vector>

#include "probgrasp/core/triangle_mesh.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::fusion {

/// The unit of SurfacePoint::sigma in a written cloud: truncation units as extracted
/// (eq 53-54, THESIS-NOTES note 2), or metres (sigma * truncation_m, see sigmaInMetres).
enum class SigmaUnit { Truncation, Metres };

/// The header comment that states the sigma unit (PLY `comment`, PCD `#` line).
std::string sigmaUnitComment(SigmaUnit unit);

/// The points with sigma multiplied by `truncation_m` (truncation units -> metres).
std::vector<SurfacePoint> sigmaInMetres(std::vector<SurfacePoint> points, double truncation_m);

/// Binary little-endian PLY by default, ASCII when `ascii`. `sigma_unit` names the unit the
/// points' sigma is already in (the header says it; values are written as given).
void writeSurfacePly(const std::filesystem::path& path, const std::vector<SurfacePoint>& points, bool ascii = false,
                     SigmaUnit sigma_unit = SigmaUnit::Truncation);
/// Reads a file written by writeSurfacePly (binary or ASCII; w1 = w2 = weight). Throws
/// DataError naming the file for a missing, foreign or truncated file.
std::vector<SurfacePoint> readSurfacePly(const std::filesystem::path& path);

/// Mesh PLY: vertices `x y z` (+ `nx ny nz` when normals has one per vertex), faces.
void writeMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                  const std::vector<Eigen::Vector3f>& normals = {}, bool ascii = false);

}  // namespace probgrasp::fusion
