#pragma once
// Object instances (a mesh placed at a pose) and scenes (what a sequence looks at).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/transform.hpp"
#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp {

struct ObjectInstance {
  std::string name;      ///< e.g. "Zigzag", "gear_03"
  std::string category;  ///< e.g. ROBI "large_size" | "complex_shape" | "high_gloss", or a material class
  int id = 0;            ///< object id as rendered into id images (0 = background)
  Transform T_W_O = Transform::Identity();   ///< object in world
  std::shared_ptr<const TriangleMesh> mesh;  ///< in the object frame [m]; may be null
  std::string mesh_path;                     ///< where the mesh came from, if a file

  /// World-frame bounding box of the placed mesh, when a mesh is known.
  std::optional<Eigen::AlignedBox3d> worldBounds() const;
};

struct Scene {
  std::string name;
  std::vector<ObjectInstance> objects;
  /// Static parts that are not objects (bin, table); excluded from object metrics.
  std::vector<ObjectInstance> fixtures;

  /// All object meshes in world coordinates, merged.
  TriangleMesh objectsInWorld() const;
};

/// JSON for `dataset info`: name, category, id, pose, bbox [x0,y0,z0,x1,y1,z1] when known.
nlohmann::json toJson(const ObjectInstance& object);

}  // namespace probgrasp
