#pragma once
// Any PLY the toolkit writes or reads (surface clouds x y z nx ny nz sigma weight, the
// eval exports with red green blue sigma error_mm, meshes with faces), ASCII or binary
// little endian: every scalar vertex property as float, faces fan-triangulated.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace probgrasp::report {

struct PlyData {
  size_t vertex_count = 0;
  std::vector<std::string> vertex_properties;        ///< in file order
  std::map<std::string, std::vector<float>> vertex;  ///< property name -> one value per vertex
  std::vector<std::uint32_t> triangles;              ///< 3 indices per triangle
  bool has(const std::string& name) const { return vertex.count(name) > 0; }
};

/// Throws DataError naming the file and the field (header line, element, vertex index).
PlyData readPly(const std::filesystem::path& path);

}  // namespace probgrasp::report
