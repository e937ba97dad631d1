#pragma once
// The files `fuse` writes for tools that do not read our formats, chosen by extension:
// surface clouds as PLY or PCD (PCL), meshes as PLY or OBJ (assimp), and the dense grid as
// NumPy .npz. Header-only like fuse_options.hpp; the Python module's Volume.save_* use the
// same functions.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/fusion/dense_grid.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/mesh.hpp"
#include "probgrasp/fusion/surface_io.hpp"
#include "probgrasp/fusion/surface_pcd.hpp"
#include "probgrasp/geometry/mesh_obj.hpp"
#include "probgrasp/io/npz.hpp"

namespace probgrasp::cli {

inline std::string lowerExtension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

/// `.pcd`: binary PCD; anything else: PLY (binary, or ASCII with `ascii`). Returns the
/// format written ("pcd-binary", "ply-binary", "ply-ascii").
inline std::string writeSurfaceCloud(const std::filesystem::path& path, const std::vector<fusion::SurfacePoint>& points,
                                     bool ascii, fusion::SigmaUnit sigma_unit = fusion::SigmaUnit::Truncation) {
  if (lowerExtension(path) == ".pcd") {
    fusion::writeSurfacePcd(path, points, sigma_unit);
    return "pcd-binary";
  }
  fusion::writeSurfacePly(path, points, ascii, sigma_unit);
  return ascii ? "ply-ascii" : "ply-binary";
}

/// `.obj`: Wavefront OBJ; anything else: PLY. Returns the format written.
inline std::string writeMesh(const std::filesystem::path& path, const fusion::MeshResult& mesh, bool ascii) {
  if (lowerExtension(path) == ".obj") {
    geometry::writeMeshObj(mesh.mesh, path.string(), mesh.normals);
    return "obj";
  }
  fusion::writeMeshPly(path, mesh.mesh, mesh.normals, ascii);
  return ascii ? "ply-ascii" : "ply-binary";
}

/// The dense grid (fusion/dense_grid.hpp) as .npz: float32 (nx, ny, nz) arrays mu, W, sigma
/// (and tau_sq, v for volumes with those channels), float64 box_m (2, 3) = [min; max]
/// corner [m], origin_m (3), voxel_size_m and truncation_m (scalars [m]), and metadata_json
/// (bytes: the volume's metadata: variant, parameters). Voxel (i, j, k) has its centre at
/// origin_m + (i + 0.5, j + 0.5, k + 0.5) * voxel_size_m.
inline void writeVolumeNpz(const std::filesystem::path& path, const fusion::TsdfVolume& vol) {
  const Eigen::Vector3i n = vol.voxelDims();
  const std::vector<std::int64_t> shape = {n.x(), n.y(), n.z()};
  static const char* const kNames[] = {"mu", "W", "tau_sq", "v"};
  std::vector<std::vector<float>> channels;
  for (int c = 0; c < std::min(vol.channels(), 4); ++c) channels.push_back(fusion::denseChannel(vol, c));
  const std::vector<float> sigma = fusion::sigmaFromWeights(channels.at(1));
  const Eigen::AlignedBox3d box = vol.box();
  const double box_m[6] = {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z()};
  const double origin_m[3] = {vol.origin().x(), vol.origin().y(), vol.origin().z()};
  const double h = vol.voxelSize(), xi = vol.truncation();
  const std::string meta = vol.metadata.dump();
  std::vector<io::NpyArray> arrays;
  for (size_t c = 0; c < channels.size(); ++c)
    arrays.push_back({kNames[c], "<f4", shape, channels[c].data(), channels[c].size() * sizeof(float)});
  arrays.push_back({"sigma", "<f4", shape, sigma.data(), sigma.size() * sizeof(float)});
  arrays.push_back({"box_m", "<f8", {2, 3}, box_m, sizeof(box_m)});
  arrays.push_back({"origin_m", "<f8", {3}, origin_m, sizeof(origin_m)});
  arrays.push_back({"voxel_size_m", "<f8", {}, &h, sizeof(h)});
  arrays.push_back({"truncation_m", "<f8", {}, &xi, sizeof(xi)});
  arrays.push_back({"metadata_json", "|S" + std::to_string(meta.size()), {}, meta.data(), meta.size()});
  io::writeNpz(path, arrays);
}

}  // namespace probgrasp::cli
