// YCB models: find the object folder, read model.urdf with urdfdom, load the mesh with
// geometry::loadMesh (assimp; OBJ groups with polygon faces are triangulated there) and
// bake the URDF element's scale and origin into the vertices.
#include "probgrasp/synth/ycb_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include <urdf_parser/urdf_parser.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/geometry/mesh_io.hpp"

namespace fs = std::filesystem;

namespace probgrasp::synth {
namespace {

constexpr const char* kVisualMesh = "textured_simple_reoriented.obj";
constexpr const char* kCollisionMesh = "collision_vhacd.obj";

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

// The URDF element (visual or collision) whose mesh file is `file`, if any.
struct MeshElement {
  bool found = false;
  Eigen::Vector3d scale{1, 1, 1};
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
};

template <class Element>
void consider(const std::shared_ptr<Element>& e, const std::string& file, MeshElement& out) {
  if (out.found || !e || !e->geometry || e->geometry->type != urdf::Geometry::MESH) return;
  const auto mesh = std::dynamic_pointer_cast<urdf::Mesh>(e->geometry);
  if (!mesh || fs::path(mesh->filename).filename() != file) return;
  out.found = true;
  out.scale = Eigen::Vector3d(mesh->scale.x, mesh->scale.y, mesh->scale.z);
  out.origin = toIsometry(e->origin);
}

urdf::ModelInterfaceSharedPtr parseUrdf(const fs::path& urdf_path) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDFFile(urdf_path.string());
  } catch (const std::exception& e) {
    throwDataError(urdf_path.string(), "", std::string("cannot parse URDF: ") + e.what());
  }
  if (!model || !model->getRoot()) throwDataError(urdf_path.string(), "robot", "cannot parse URDF (no root link)");
  return model;
}

/// Every mesh element's scale must be three finite numbers > 0 (a NaN scale would make every
/// vertex NaN, a negative one would mirror the faces inwards). Read from the XML itself:
/// urdfdom cannot parse "nan" and then drops the whole visual and collision of the link
/// without an error, so its model would show no mesh (and loadYcbModel would fall back to
/// scale 1). TinyXML is urdfdom's own XML reader.
void checkMeshScales(const urdf::ModelInterface& model, const fs::path& urdf_path) {
  const std::string src = urdf_path.string();
  TiXmlDocument doc;
  if (!doc.LoadFile(src)) throwDataError(src, "", std::string("cannot parse URDF XML: ") + doc.ErrorDesc());
  const TiXmlElement* robot = doc.RootElement();
  size_t xml_meshes = 0;
  for (const TiXmlElement* link = robot ? robot->FirstChildElement("link") : nullptr; link;
       link = link->NextSiblingElement("link")) {
    const char* link_name = link->Attribute("name");
    for (const char* kind : {"visual", "collision"}) {
      int index = 0;
      for (const TiXmlElement* e = link->FirstChildElement(kind); e; e = e->NextSiblingElement(kind), ++index) {
        const TiXmlElement* geometry = e->FirstChildElement("geometry");
        const TiXmlElement* mesh = geometry ? geometry->FirstChildElement("mesh") : nullptr;
        if (!mesh) continue;
        ++xml_meshes;
        const char* scale = mesh->Attribute("scale");
        if (!scale) continue;  // URDF default: 1 1 1
        const std::string field = std::string("link ") + (link_name ? link_name : "?") + " " + kind + "[" +
                                  std::to_string(index) + "].geometry.mesh.scale";
        std::istringstream words(scale);
        std::vector<double> s;
        for (std::string w; words >> w;) {
          char* end = nullptr;
          const double v = std::strtod(w.c_str(), &end);
          if (end == w.c_str() || *end != '\0') throwDataError(src, field, "'" + w + "' is not a number");
          s.push_back(v);
        }
        if (s.size() != 3) throwDataError(src, field, "need three numbers, got '" + std::string(scale) + "'");
        for (const double v : s)
          if (!std::isfinite(v) || !(v > 0))
            throwDataError(src, field, "must be three finite numbers > 0, got '" + std::string(scale) + "'");
      }
    }
  }
  // Whatever else urdfdom refused in a mesh element, it dropped silently: compare counts.
  size_t parsed = 0;
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  for (const auto& l : links) {
    for (const auto& v : l->visual_array)
      parsed += v && v->geometry && v->geometry->type == urdf::Geometry::MESH ? 1 : 0;
    for (const auto& c : l->collision_array)
      parsed += c && c->geometry && c->geometry->type == urdf::Geometry::MESH ? 1 : 0;
  }
  if (parsed != xml_meshes)
    throwDataError(src, "mesh",
                   std::to_string(xml_meshes) + " mesh elements in the XML, urdfdom parsed " + std::to_string(parsed) +
                       " (see its log above for the element it refused)");
}

}  // namespace

std::vector<fs::path> ycbRootCandidates(const std::string& explicit_root) {
  if (!explicit_root.empty()) return {fs::path(explicit_root)};
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("PROBGRASP_YCB_DIR"); env && *env) roots.emplace_back(env);
  // The repository's copy (datasets/ycb of the source tree this library was built from),
  // then the installed one (cmake --install puts it under PREFIX/share/probgrasp/datasets):
  // next to the running program's bin/ (an installed tree that was moved), else the
  // configured prefix.
  roots.push_back(fs::path(PROBGRASP_SOURCE_DATASETS_DIR) / "ycb");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path next_to_exe = exe.parent_path().parent_path() / "share" / "probgrasp" / "datasets" / "ycb";
    if (next_to_exe != fs::path(PROBGRASP_INSTALL_DATASETS_DIR) / "ycb") roots.push_back(next_to_exe);
  }
  roots.push_back(fs::path(PROBGRASP_INSTALL_DATASETS_DIR) / "ycb");
  return roots;
}

fs::path findYcbRoot(const std::string& explicit_root) {
  const auto roots = ycbRootCandidates(explicit_root);
  std::string tried;
  std::error_code ec;
  for (const auto& r : roots) {
    if (fs::is_directory(r, ec)) return r;
    tried += (tried.empty() ? "" : ", ") + r.string();
  }
  throw DataError("YCB objects: no folder found (tried " + tried + "; set ycb_root= in the spec or PROBGRASP_YCB_DIR)");
}

fs::path findYcbObject(const std::string& name, const std::string& explicit_root) {
  const auto roots = ycbRootCandidates(explicit_root);
  std::string tried;
  std::error_code ec;
  for (const auto& r : roots) {
    if (fs::is_regular_file(r / name / "model.urdf", ec)) return r / name;
    tried += (tried.empty() ? "" : ", ") + (r / name).string();
  }
  throw DataError("YCB object '" + name + "': no " + name + "/model.urdf found (folders tried: " + tried +
                  "; set ycb_root= in the spec or PROBGRASP_YCB_DIR)");
}

YcbModel loadYcbModel(const fs::path& dir) {
  YcbModel m;
  m.name = dir.filename().string();
  const fs::path urdf_path = dir / "model.urdf";
  const urdf::ModelInterfaceSharedPtr model = parseUrdf(urdf_path);
  checkMeshScales(*model, urdf_path);
  std::error_code ec;
  const bool visual = fs::is_regular_file(dir / kVisualMesh, ec);
  const std::string file = visual ? kVisualMesh : kCollisionMesh;
  m.mesh_path = dir / file;
  if (!fs::is_regular_file(m.mesh_path, ec))
    throwDataError(dir.string(), "", std::string("neither ") + kVisualMesh + " nor " + kCollisionMesh + " present");

  // The element that references the chosen file carries its scale and origin; a URDF
  // whose visual names another file (e.g. textured.obj) still has the collision element.
  MeshElement el;
  const auto root = model->getRoot();
  for (const auto& v : root->visual_array) consider(v, file, el);
  consider(root->visual, file, el);
  for (const auto& c : root->collision_array) consider(c, file, el);
  consider(root->collision, file, el);
  if (!el.found) {
    // No element names this file: take the scale and origin of the collision element,
    // which describes the same object (VHACD of the visual mesh).
    const auto c = root->collision;
    if (c && c->geometry && c->geometry->type == urdf::Geometry::MESH) {
      const auto mesh = std::dynamic_pointer_cast<urdf::Mesh>(c->geometry);
      el.scale = Eigen::Vector3d(mesh->scale.x, mesh->scale.y, mesh->scale.z);
      el.origin = toIsometry(c->origin);
    }
  }
  if (!(el.scale.array() > 0).all()) throwDataError(urdf_path.string(), "mesh.scale", "must be positive");
  m.scale = el.scale;
  m.mesh = geometry::loadMesh(m.mesh_path.string(), 1.0);
  for (auto& v : m.mesh.vertices) {
    const Eigen::Vector3d p = el.origin * (v.cast<double>().cwiseProduct(el.scale));
    v = p.cast<float>();
  }
  // A mirroring scale (negative) is rejected above, so faces stay outward.
  return m;
}

std::vector<YcbObjectInfo> listYcbObjects(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throwDataError(root.string(), "", "not a folder");
  std::vector<YcbObjectInfo> out;
  for (const auto& e : fs::directory_iterator(root)) {
    const fs::path urdf_path = e.path() / "model.urdf";
    if (!e.is_directory() || !fs::is_regular_file(urdf_path, ec)) continue;
    const auto model = parseUrdf(urdf_path);
    checkMeshScales(*model, urdf_path);
    YcbObjectInfo o;
    o.name = e.path().filename().string();
    o.dir = e.path();
    o.visual_mesh = fs::is_regular_file(e.path() / kVisualMesh, ec);
    o.mesh_path = e.path() / (o.visual_mesh ? kVisualMesh : kCollisionMesh);
    const auto& inertial = model->getRoot()->inertial;
    if (!inertial || !(inertial->mass > 0))
      throwDataError(urdf_path.string(), "inertial.mass", "missing or not positive [kg]");
    o.mass_kg = inertial->mass;
    out.push_back(o);
  }
  std::sort(out.begin(), out.end(), [](const YcbObjectInfo& a, const YcbObjectInfo& b) { return a.name < b.name; });
  return out;
}

}  // namespace probgrasp::synth
