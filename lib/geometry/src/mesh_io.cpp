// Mesh files through assimp, merged into one TriangleMesh in the file's root frame.
#include "probgrasp/geometry/mesh_io.hpp"

#include "probgrasp/geometry/polygon.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <unordered_map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "ply_declared_size.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::geometry {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

/// Welds vertices with bit-identical positions (assimp keeps duplicates that differ in
/// normals or texture coordinates, and across meshes / OBJ groups) and drops triangles
/// that collapse onto an edge or point.
struct Welder {
  struct Hash {
    size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      return (static_cast<size_t>(k[0]) * 73856093u) ^ (static_cast<size_t>(k[1]) * 19349663u) ^
             (static_cast<size_t>(k[2]) * 83492791u);
    }
  };
  std::unordered_map<std::array<std::uint32_t, 3>, int, Hash> index;
  TriangleMesh mesh;

  int add(const Eigen::Vector3f& p) {
    std::array<std::uint32_t, 3> key;
    for (int c = 0; c < 3; ++c) {
      const float v = p[c] == 0.0f ? 0.0f : p[c];  // -0 and +0 are one position
      std::memcpy(&key[c], &v, sizeof(float));
    }
    const auto [it, inserted] = index.try_emplace(key, static_cast<int>(mesh.vertices.size()));
    if (inserted) {
      mesh.vertices.push_back(p);
    }
    return it->second;
  }
};

void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent, double scale, Welder& welder) {
  const Eigen::Matrix4d T = parent * toEigen(node.mTransformation);
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[i]];
    std::vector<int> map(mesh.mNumVertices);
    std::vector<Eigen::Vector3d> world(mesh.mNumVertices);
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector4d q = T * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      world[v] = scale * q.head<3>() / q.w();
      map[v] = welder.add(world[v].cast<float>());
    }
    // A mirroring node transform would turn the faces inside out: swap the winding back.
    const bool mirrored = T.topLeftCorner<3, 3>().determinant() < 0;
    auto emit = [&](unsigned a, unsigned b, unsigned c) {
      const Eigen::Vector3i t =
          mirrored ? Eigen::Vector3i(map[a], map[c], map[b]) : Eigen::Vector3i(map[a], map[b], map[c]);
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) {
        welder.mesh.triangles.push_back(t);
      }
    };
    std::vector<Eigen::Vector3d> polygon;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices < 3) {
        continue;  // points and lines (removed by SortByPType anyway)
      }
      if (face.mNumIndices == 3) {
        emit(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
        continue;
      }
      polygon.clear();
      for (unsigned j = 0; j < face.mNumIndices; ++j) {
        polygon.push_back(world[face.mIndices[j]]);
      }
      for (const auto& t : triangulatePolygon(polygon)) {
        emit(face.mIndices[t[0]], face.mIndices[t[1]], face.mIndices[t[2]]);
      }
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    collect(scene, *node.mChildren[c], T, scale, welder);
  }
}

}  // namespace

TriangleMesh loadMesh(const std::string& path, double scale_to_m) {
  if (!(scale_to_m > 0) || !std::isfinite(scale_to_m)) {
    throwUsageError("scale_to_m", "must be a positive finite number");
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throwDataError(path, "", "mesh file does not exist");
  }
  if (!fs::is_regular_file(path, ec)) {
    throwDataError(path, "", "not a regular file");
  }

  detail::refusePlyCountsBeyondFile(path);
  Assimp::Importer importer;
  // Keep only positions so that JoinIdenticalVertices merges by position; drop points and
  // lines; keep the file's own axes (no COLLADA up-axis rotation; its <unit> is applied).
  // Polygons are triangulated here (polygon.hpp), not by aiProcess_Triangulate, which
  // gets some concave polygons wrong in assimp 5.2.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                                          aiComponent_COLORS | aiComponent_TEXCOORDS |
                                                          aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                                          aiComponent_TEXTURES | aiComponent_LIGHTS |
                                                          aiComponent_CAMERAS | aiComponent_MATERIALS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const unsigned flags = aiProcess_RemoveComponent | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                         aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    const std::string why = importer.GetErrorString();
    throwDataError(path, "mesh", "cannot read: " + (why.empty() ? std::string("unknown format or corrupt file") : why));
  }
  Welder welder;
  collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), scale_to_m, welder);
  TriangleMesh mesh = std::move(welder.mesh);
  if (mesh.triangles.empty()) {
    throwDataError(path, "mesh", "contains no triangles");
  }
  mesh.validate(path);
  spdlog::debug("{}: {} vertices, {} triangles", path, mesh.vertexCount(), mesh.triangleCount());
  return mesh;
}

namespace {

void putLE32(std::ostream& out, std::uint32_t v) {
  const char b[4] = {static_cast<char>(v & 0xFF), static_cast<char>((v >> 8) & 0xFF),
                     static_cast<char>((v >> 16) & 0xFF), static_cast<char>((v >> 24) & 0xFF)};
  out.write(b, 4);
}

}  // namespace

void writeMeshPly(const TriangleMesh& mesh, const std::string& path, bool ascii, const std::string& unit) {
  mesh.validate(path);
  writeFileAtomically(
      path,
      [&](std::ostream& out) {
        out << "ply\n"
            << (ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n") << "comment probgrasp mesh, "
            << unit << "\n"
            << "element vertex " << mesh.vertices.size() << "\n"
            << "property float x\nproperty float y\nproperty float z\n"
            << "element face " << mesh.triangles.size() << "\n"
            << "property list uchar int vertex_indices\n"
            << "end_header\n";
        if (ascii) {
          // fmt prints the shortest representation that reads back to the same float.
          for (const auto& v : mesh.vertices) {
            out << fmt::format("{} {} {}\n", v.x(), v.y(), v.z());
          }
          for (const auto& t : mesh.triangles) {
            out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
          }
          return;
        }
        for (const auto& v : mesh.vertices) {
          for (int c = 0; c < 3; ++c) {
            std::uint32_t bits;
            const float f = v[c];
            std::memcpy(&bits, &f, sizeof bits);
            putLE32(out, bits);
          }
        }
        for (const auto& t : mesh.triangles) {
          out.put(3);
          for (int c = 0; c < 3; ++c) {
            putLE32(out, static_cast<std::uint32_t>(t[c]));
          }
        }
      },
      !ascii);
}

}  // namespace probgrasp::geometry
