#include "probgrasp/geometry/mesh_obj.hpp"

#include <assimp/material.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>

#include <memory>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::geometry {

void writeMeshObj(const TriangleMesh& mesh, const std::string& path, const std::vector<Eigen::Vector3f>& normals) {
  // A one-mesh, one-material scene (assimp's exporters require a material); the scene's
  // destructor frees every array allocated here with new[].
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode();
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = 1;
  auto* m = new aiMesh();
  scene->mMeshes = new aiMesh* [1] { m };
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  const auto nv = static_cast<unsigned>(mesh.vertices.size());
  m->mNumVertices = nv;
  m->mVertices = new aiVector3D[nv];
  for (unsigned i = 0; i < nv; ++i)
    m->mVertices[i] = aiVector3D(mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z());
  if (normals.size() == mesh.vertices.size() && nv > 0) {
    m->mNormals = new aiVector3D[nv];
    for (unsigned i = 0; i < nv; ++i) m->mNormals[i] = aiVector3D(normals[i].x(), normals[i].y(), normals[i].z());
  }
  m->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  m->mFaces = new aiFace[m->mNumFaces];
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    m->mFaces[f].mNumIndices = 3;
    m->mFaces[f].mIndices =
        new unsigned[3]{static_cast<unsigned>(mesh.triangles[f].x()), static_cast<unsigned>(mesh.triangles[f].y()),
                        static_cast<unsigned>(mesh.triangles[f].z())};
  }
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), "objnomtl");
  if (!blob) throwDataError(path, "", std::string("assimp cannot export OBJ: ") + exporter.GetErrorString());
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(static_cast<const char*>(blob->data), static_cast<std::streamsize>(blob->size));
  });
}

}  // namespace probgrasp::geometry
