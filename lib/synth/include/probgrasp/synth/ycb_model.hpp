#pragma once
// YCB objects of the pybullet-object-models collection (datasets/ycb/NAME/ in the repository):
// model.urdf + textured_simple_reoriented.obj (or collision_vhacd.obj when the visual mesh
// is not there), in metres. The URDF's <mesh scale> and the element's <origin> are baked
// into the returned mesh, so the mesh is in the URDF link frame (z up for the
// "reoriented" models).
#include <filesystem>
#include <string>
#include <vector>

#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::synth {

/// Candidate YCB roots in order: `explicit_root` (spec key ycb_root) if non-empty, else
/// env PROBGRASP_YCB_DIR if set, then the source tree's datasets/ycb (compiled in), then
/// the installed PREFIX/share/probgrasp/datasets/ycb.
std::vector<std::filesystem::path> ycbRootCandidates(const std::string& explicit_root);

/// The first candidate root that is a folder; throws DataError naming every folder tried.
std::filesystem::path findYcbRoot(const std::string& explicit_root);

/// The first candidate root that has NAME/model.urdf; throws DataError naming the object
/// and every folder tried otherwise.
std::filesystem::path findYcbObject(const std::string& name, const std::string& explicit_root);

struct YcbModel {
  std::string name;
  std::filesystem::path mesh_path;  ///< the OBJ file used
  Eigen::Vector3d scale{1, 1, 1};   ///< from the URDF <mesh scale>
  TriangleMesh mesh;                ///< link frame [m], scale and origin applied
};

/// Loads NAME from `object_dir` (= findYcbObject(...)). Throws DataError naming the file
/// for a bad URDF or mesh.
YcbModel loadYcbModel(const std::filesystem::path& object_dir);

struct YcbObjectInfo {
  std::string name;  ///< folder name, e.g. YcbMustardBottle (the synth:tabletop object=)
  std::filesystem::path dir;
  bool visual_mesh = false;         ///< textured_simple_reoriented.obj present (else the collision mesh is used)
  std::filesystem::path mesh_path;  ///< the mesh loadYcbModel uses (metres after the URDF scale)
  double mass_kg = 0;               ///< URDF <inertial><mass>
};

/// Every ROOT/NAME/model.urdf, sorted by name. DataError naming the file for a bad URDF
/// or a missing / non-positive mass, and for a ROOT that is not a folder.
std::vector<YcbObjectInfo> listYcbObjects(const std::filesystem::path& root);

}  // namespace probgrasp::synth
