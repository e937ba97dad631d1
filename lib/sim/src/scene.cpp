// Scene construction (scene.hpp): layout by seed, YCB physics from the URDF, settling,
// the start view and, for clutter, the least visible object as target.
#include "probgrasp/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <urdf_parser/urdf_parser.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/look_at.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/sim/execution.hpp"
#include "probgrasp/sim/mass_properties.hpp"
#include "probgrasp/synth/ycb_model.hpp"

namespace probgrasp::sim {
namespace {

constexpr std::uint64_t kLayoutStream = 11, kStartStream = 12;
constexpr double kDeg = M_PI / 180.0;

// Mass [kg] and centre of mass (link frame) of a YCB model.urdf.
std::pair<double, Eigen::Vector3d> urdfInertial(const std::filesystem::path& urdf_path) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDFFile(urdf_path.string());
  } catch (const std::exception& e) {
    throwDataError(urdf_path.string(), "", std::string("cannot parse URDF: ") + e.what());
  }
  if (!model || !model->getRoot() || !model->getRoot()->inertial)
    throwDataError(urdf_path.string(), "link.inertial", "missing (mass and centre of mass are needed)");
  const auto& in = *model->getRoot()->inertial;
  if (!(in.mass > 0)) throwDataError(urdf_path.string(), "inertial.mass", "must be positive");
  return {in.mass, Eigen::Vector3d(in.origin.position.x, in.origin.position.y, in.origin.position.z)};
}

Transform poseAt(const Eigen::Vector2d& xy, double z, double yaw) {
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(xy.x(), xy.y(), z);
  return T;
}

// Rests the object's lowest point on the table top.
void restOnTable(SimObject& o, double top) {
  double zmin = std::numeric_limits<double>::infinity();
  for (const auto& v : o.mesh->vertices) zmin = std::min(zmin, (o.T_W_O * v.cast<double>()).z());
  o.T_W_O.pretranslate(Eigen::Vector3d(0, 0, top - zmin + 1e-4));
}

// The convex parts of a YCB collision_vhacd.obj ('o'/'g' starts a part, 'v' adds a vertex),
// mapped into the link frame by the URDF collision element's scale and origin.
std::vector<std::vector<Eigen::Vector3d>> vhacdParts(const std::filesystem::path& dir) {
  const std::filesystem::path urdf_path = dir / "model.urdf", obj = dir / "collision_vhacd.obj";
  std::vector<std::vector<Eigen::Vector3d>> parts;
  std::ifstream in(obj);
  if (!in) return parts;  // no decomposition: the hull of the visual mesh
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path.string());
  if (!model || !model->getRoot() || !model->getRoot()->collision)
    throwDataError(urdf_path.string(), "link.collision", "missing (collision_vhacd.obj needs its origin)");
  const urdf::Collision& c = *model->getRoot()->collision;
  Eigen::Vector3d scale(1, 1, 1);
  if (c.geometry && c.geometry->type == urdf::Geometry::MESH) {
    const auto& m = static_cast<const urdf::Mesh&>(*c.geometry);
    scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
  }
  double qx, qy, qz, qw;
  c.origin.rotation.getQuaternion(qx, qy, qz, qw);
  Transform T = Transform::Identity();
  T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(c.origin.position.x, c.origin.position.y, c.origin.position.z);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.rfind("o ", 0) == 0 || line.rfind("g ", 0) == 0) {
      if (parts.empty() || !parts.back().empty()) parts.emplace_back();
    } else if (line.rfind("v ", 0) == 0) {
      std::istringstream ss(line.substr(2));
      Eigen::Vector3d v;
      if (!(ss >> v.x() >> v.y() >> v.z()) || !v.allFinite())
        throwDataError(obj.string(), "line " + std::to_string(line_no), "bad vertex");
      if (parts.empty()) parts.emplace_back();
      parts.back().push_back(T * scale.cwiseProduct(v));
    }
  }
  if (!parts.empty() && parts.back().empty()) parts.pop_back();
  for (const auto& part : parts)
    if (part.size() < 4) throwDataError(obj.string(), "", "a convex part has fewer than 4 vertices");
  return parts;
}

SimObject ycbObject(const std::string& name, const SceneParams& p) {
  const auto dir = synth::findYcbObject(name, p.ycb_root);
  synth::YcbModel m = synth::loadYcbModel(dir);
  SimObject o;
  o.kind = name;
  const auto [mass, com] = urdfInertial(dir / "model.urdf");
  o.mass_kg = mass;
  o.com_O_m = com;
  const MassProperties mp = meshMassProperties(m.mesh, mass, m.mesh_path.string(), &com);
  o.inertia_kg_m2 = mp.inertia_kg_m2;
  o.mesh = std::make_shared<TriangleMesh>(std::move(m.mesh));
  if (m.mesh_path.filename() != "collision_vhacd.obj") o.collision_parts_O = vhacdParts(dir);
  return o;
}

SimObject proceduralObject(bool box, Rng& rng, const SceneParams& p) {
  SimObject o;
  const double h = uniform(rng, p.height_min_m, p.height_max_m);
  TriangleMesh mesh;
  if (box) {
    o.kind = "box";
    o.size_m = Eigen::Vector3d(uniform(rng, p.box_side_min_m, p.box_side_max_m),
                               uniform(rng, p.box_side_min_m, p.box_side_max_m), h);
    mesh = geometry::makeBox(o.size_m);
  } else {
    o.kind = "cylinder";
    const double r = uniform(rng, p.radius_min_m, p.radius_max_m);
    o.size_m = Eigen::Vector3d(2 * r, 2 * r, h);
    mesh = geometry::makeCylinder(r, h);
  }
  const double volume = mesh.signedVolume();
  const MassProperties mp = meshMassProperties(mesh, p.density_kg_m3 * volume, o.kind);
  o.mass_kg = mp.mass_kg;
  o.com_O_m = mp.centroid_m;
  o.inertia_kg_m2 = mp.inertia_kg_m2;
  o.mesh = std::make_shared<TriangleMesh>(std::move(mesh));
  return o;
}

double footprintRadius(const SimObject& o) {
  double r = 0;
  for (const auto& v : o.mesh->vertices) r = std::max(r, v.head<2>().cast<double>().norm());
  return r;
}

}  // namespace

Setup parseSetup(const std::string& name, const std::string& field) {
  if (name == "single") return Setup::Single;
  if (name == "clutter") return Setup::Clutter;
  throwUsageError(field, "unknown setup '" + name + "' (expected single | clutter)");
}

std::string setupName(Setup s) { return s == Setup::Single ? "single" : "clutter"; }

Eigen::AlignedBox3d SimObject::worldBounds() const {
  Eigen::AlignedBox3d b;
  for (const auto& v : mesh->vertices) b.extend(T_W_O * v.cast<double>());
  return b;
}

void SceneParams::validate(const std::string& source) const {
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throwUsageError(name, source + ": must be a positive number");
  };
  positive(table_size_m.x(), "table_size_m");
  positive(table_size_m.y(), "table_size_m");
  positive(table_thickness_m, "table_thickness_m");
  positive(box_side_min_m, "box_side_min_m");
  positive(radius_min_m, "radius_min_m");
  positive(height_min_m, "height_min_m");
  positive(density_kg_m3, "density_kg_m3");
  if (box_side_max_m < box_side_min_m) throwUsageError("box_side_max_m", source + ": must be >= box_side_min_m");
  if (radius_max_m < radius_min_m) throwUsageError("radius_max_m", source + ": must be >= radius_min_m");
  if (height_max_m < height_min_m) throwUsageError("height_max_m", source + ": must be >= height_min_m");
  if (clutter_objects < 1) throwUsageError("clutter_objects", source + ": must be >= 1");
  if (ycb_objects.empty()) throwUsageError("ycb_objects", source + ": must name at least one object");
}

Transform SimScene::tablePose() const {
  Transform T = Transform::Identity();
  T.translation() = Eigen::Vector3d(params.table_centre_xy_m.x(), params.table_centre_xy_m.y(),
                                    params.table_top_z_m - params.table_thickness_m / 2);
  return T;
}

Eigen::Vector3d SimScene::tableSize() const {
  return Eigen::Vector3d(params.table_size_m.x(), params.table_size_m.y(), params.table_thickness_m);
}

TriangleMesh SimScene::tableMesh() const { return geometry::makeBox(tableSize()).transformed(tablePose()); }

nlohmann::json toJson(const SimScene& s) {
  nlohmann::json objects = nlohmann::json::array();
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const SimObject& o = s.objects[i];
    const auto b = o.worldBounds();
    objects.push_back({{"kind", o.kind},
                       {"id", o.id},
                       {"mass_kg", o.mass_kg},
                       {"pose", probgrasp::toJson(o.T_W_O)},
                       {"bbox_m", {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()}},
                       {"start_visible_px", i < s.start_visible_px.size() ? s.start_visible_px[i] : 0}});
  }
  return {{"setup", setupName(s.setup)}, {"seed", s.seed}, {"target", s.target}, {"objects", objects}};
}

SimScene makeSimScene(Setup setup, std::uint64_t seed, const SceneParams& p, const StartView& start) {
  p.validate("scene");
  SimScene s;
  s.setup = setup;
  s.seed = seed;
  s.params = p;
  Rng rng = makeRng(seed, kLayoutStream);
  if (setup == Setup::Single) {
    const size_t pick = static_cast<size_t>(uniform01(rng) * static_cast<double>(p.ycb_objects.size()));
    SimObject o = ycbObject(p.ycb_objects[std::min(pick, p.ycb_objects.size() - 1)], p);
    const Eigen::Vector2d xy(p.region_centre_xy_m.x() + uniform(rng, -1, 1) * p.single_half_extent_m.x(),
                             p.region_centre_xy_m.y() + uniform(rng, -1, 1) * p.single_half_extent_m.y());
    o.T_W_O = poseAt(xy, 0, uniform(rng, -M_PI, M_PI));
    restOnTable(o, p.table_top_z_m);
    s.objects.push_back(std::move(o));
  } else {
    int attempts = 0;
    while (static_cast<int>(s.objects.size()) < p.clutter_objects && attempts < p.clutter_max_attempts) {
      ++attempts;
      SimObject o = proceduralObject(uniform01(rng) < 0.5, rng, p);
      const Eigen::Vector2d xy(p.region_centre_xy_m.x() + uniform(rng, -1, 1) * p.clutter_half_extent_m.x(),
                               p.region_centre_xy_m.y() + uniform(rng, -1, 1) * p.clutter_half_extent_m.y());
      o.T_W_O = poseAt(xy, 0, uniform(rng, -M_PI, M_PI));
      const double r = footprintRadius(o);
      bool overlap = false;
      for (const SimObject& q : s.objects)
        if ((q.T_W_O.translation().head<2>() - xy).norm() < r + footprintRadius(q) + p.clutter_gap_m) overlap = true;
      if (overlap) continue;
      restOnTable(o, p.table_top_z_m);
      s.objects.push_back(std::move(o));
    }
  }
  for (size_t i = 0; i < s.objects.size(); ++i) s.objects[i].id = static_cast<int>(i) + 1;
  // Settle (the YCB meshes rest on their lowest vertex, not necessarily stably).
  PhysicsParams physics;
  const auto rest = settleObjects(s, physics, p.settle_time_s);
  for (size_t i = 0; i < s.objects.size(); ++i) s.objects[i].T_W_O = rest[i];

  // Start view around the objects' centre, with jitter.
  Rng srng = makeRng(seed, kStartStream);
  Eigen::AlignedBox3d all;
  for (const SimObject& o : s.objects) all.extend(o.worldBounds());
  const Eigen::Vector3d c = all.center();
  const double th = (start.theta_deg + uniform(srng, -1, 1) * start.theta_jitter_deg) * kDeg;
  const double ph = (start.phi_deg + uniform(srng, -1, 1) * start.phi_jitter_deg) * kDeg;
  const double r = start.distance_m + uniform(srng, -1, 1) * start.distance_jitter_m;
  const Eigen::Vector3d pos =
      c + r * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  s.T_W_camera_start = lookAt(pos, c);
  s.start_visible_px = visiblePixels(s, s.T_W_camera_start);
  if (setup == Setup::Clutter) {
    // The least visible object (ties: the first).
    s.target = static_cast<int>(std::min_element(s.start_visible_px.begin(), s.start_visible_px.end()) -
                                s.start_visible_px.begin());
  }
  return s;
}

std::vector<int> visiblePixels(const SimScene& s, const Transform& T_W_C) {
  geometry::Renderer renderer;
  const TriangleMesh table = s.tableMesh();
  renderer.add({&table, Transform::Identity(), -1, 0});
  for (const SimObject& o : s.objects) renderer.add({o.mesh.get(), o.T_W_O, o.id, 1});
  renderer.build();
  Intrinsics k;
  k.width = 160;
  k.height = 120;
  k.fx = k.fy = 615.0 / 4;
  k.cx = 79.5;
  k.cy = 59.5;
  const RenderedView v = renderer.render(k, T_W_C, 3.0);
  std::vector<int> count(s.objects.size(), 0);
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const int id = v.object_id(x, y);
      if (id >= 1 && id <= static_cast<int>(count.size())) ++count[static_cast<size_t>(id - 1)];
    }
  return count;
}

}  // namespace probgrasp::sim
