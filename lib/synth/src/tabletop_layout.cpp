// makeTabletopLayout: the table, the target and the distractors. Every object stands on a
// stable face: procedural shapes on their flat bottom (the sphere on its lowest point),
// YCB models in their URDF orientation (the "reoriented" meshes are upright), turned by a
// random yaw about the vertical, which keeps the resting face. Distractors are placed by
// rejection sampling of footprint circles (bounding circle in x-y), so objects never
// overlap; no physics is needed because nothing is dropped or stacked.
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"
#include "probgrasp/synth/ycb_model.hpp"

namespace probgrasp::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kLayoutStream = 0x7461626C65ULL;  // "table"

TriangleMesh proceduralMesh(const TabletopParams& p, const std::string& kind, double s) {
  if (kind == "box") return geometry::makeBox(p.box_size_m * s);
  if (kind == "cylinder") return geometry::makeCylinder(p.cylinder_radius_m * s, p.cylinder_height_m * s, 48);
  if (kind == "sphere") return geometry::makeSphere(p.sphere_radius_m * s, 4);
  if (kind == "superquadric")
    return geometry::makeSuperquadric(p.superquadric_half_axes_m * s, p.superquadric_e1, p.superquadric_e2, 48);
  throw UsageError("synth:tabletop: unknown procedural object '" + kind + "'");
}

// Radius of the footprint circle about the frame's z axis (invariant under yaw).
double footprintRadius(const TriangleMesh& m) {
  double r2 = 0;
  for (const auto& v : m.vertices) r2 = std::max(r2, static_cast<double>(v.x() * v.x() + v.y() * v.y()));
  return std::sqrt(r2);
}

// The pose that turns the mesh by `yaw` about z and puts its x-y bbox centre at `xy` with
// its lowest vertex on the table top.
Transform restingPose(const TriangleMesh& m, double yaw, const Eigen::Vector2d& xy, double table_top) {
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::AlignedBox3d b;
  for (const auto& v : m.vertices) b.extend(T.linear() * v.cast<double>());
  const Eigen::Vector3d c = b.center();
  T.translation() = Eigen::Vector3d(xy.x() - c.x(), xy.y() - c.y(), table_top - b.min().z());
  return T;
}

}  // namespace

Eigen::AlignedBox3d tabletopWorkspace(const TabletopParams& p, const Eigen::AlignedBox3d& target) {
  const double h = 0.5 * p.workspace_size_m;
  const Eigen::Vector3d c = target.center();
  const double z0 = p.table_top_z_m - p.workspace_below_table_m;
  return Eigen::AlignedBox3d(Eigen::Vector3d(c.x() - h, c.y() - h, z0),
                             Eigen::Vector3d(c.x() + h, c.y() + h, z0 + p.workspace_size_m));
}

TabletopLayout makeTabletopLayout(const TabletopParams& p) {
  p.validate("synth:tabletop parameters");
  TabletopLayout layout;
  Rng rng = makeRng(p.seed, kLayoutStream);

  // The table: a thin box with its top face at table_top_z_m.
  ObjectInstance table;
  table.name = "table";
  table.category = "fixture";
  table.id = -1;
  table.mesh = std::make_shared<TriangleMesh>(
      geometry::makeBox(Eigen::Vector3d(p.table_size_m.x(), p.table_size_m.y(), p.table_thickness_m)));
  table.T_W_O.translation() =
      Eigen::Vector3d(p.table_centre_xy_m.x(), p.table_centre_xy_m.y(), p.table_top_z_m - 0.5 * p.table_thickness_m);
  layout.scene.fixtures.push_back(table);

  // The target.
  TriangleMesh target_mesh;
  if (p.isYcb()) {
    YcbModel m = loadYcbModel(findYcbObject(p.object, p.ycb_root));
    layout.mesh_source = m.mesh_path.string();
    target_mesh = std::move(m.mesh);
  } else {
    target_mesh = proceduralMesh(p, p.object, 1.0);
    layout.mesh_source = "procedural";
  }
  const double target_yaw = 2 * kPi * uniform01(rng);
  ObjectInstance target;
  target.name = "target_" + p.object;
  target.category = p.isYcb() ? "ycb" : "procedural";
  target.id = 1;
  target.T_W_O = restingPose(target_mesh, target_yaw, p.target_xy_m, p.table_top_z_m);
  target.mesh_path = p.isYcb() ? layout.mesh_source : "";
  target.mesh = std::make_shared<TriangleMesh>(std::move(target_mesh));
  layout.target_bounds = *target.worldBounds();
  layout.scene.objects.push_back(target);
  layout.kinds.push_back(p.object);

  // Footprint circles in world x-y: centre and radius of what is placed so far.
  struct Circle {
    Eigen::Vector2d c;
    double r;
  };
  std::vector<Circle> placed;
  {
    const Eigen::Vector3d c = layout.target_bounds.center();
    const Eigen::Vector3d half = 0.5 * layout.target_bounds.sizes();
    placed.push_back({c.head<2>(), std::hypot(half.x(), half.y())});
  }
  const auto kinds = tabletopProceduralObjects();
  const Eigen::Vector2d table_lo = p.table_centre_xy_m - 0.5 * p.table_size_m;
  const Eigen::Vector2d table_hi = p.table_centre_xy_m + 0.5 * p.table_size_m;
  for (int k = 1; k < p.objects; ++k) {
    const std::string kind = kinds[std::min(kinds.size() - 1, static_cast<size_t>(uniform01(rng) * kinds.size()))];
    const double scale = uniform(rng, p.distractor_scale_min, p.distractor_scale_max);
    TriangleMesh mesh = proceduralMesh(p, kind, scale);
    const double r = footprintRadius(mesh);
    const double yaw = 2 * kPi * uniform01(rng);
    bool ok = false;
    Eigen::Vector2d xy;
    for (int trial = 0; trial < 200 && !ok; ++trial) {
      const double angle = 2 * kPi * uniform01(rng);
      const double d = placed[0].r + r + p.distractor_gap_m + p.distractor_ring_m * uniform01(rng);
      xy = placed[0].c + d * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      ok = (xy.array() - r >= table_lo.array()).all() && (xy.array() + r <= table_hi.array()).all();
      for (const auto& c : placed) ok = ok && (xy - c.c).norm() >= c.r + r + p.distractor_gap_m;
    }
    if (!ok)
      throwDataError("synth:tabletop", "objects",
                     fmt::format("no free place for distractor {} of {} (raise distractors.ring_m or lower objects)", k,
                                 p.objects - 1));
    placed.push_back({xy, r});
    ObjectInstance o;
    o.name = fmt::format("distractor_{:02d}_{}", k + 1, kind);
    o.category = "procedural";
    o.id = k + 1;
    // Procedural meshes are centred on their frame, so the x-y bbox centre is the frame
    // origin for every yaw of the box and the superquadric only approximately: place the
    // frame origin (the footprint circle's centre) at xy.
    o.T_W_O = Transform::Identity();
    o.T_W_O.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    o.T_W_O.translation() = Eigen::Vector3d(xy.x(), xy.y(), p.table_top_z_m - mesh.bounds().min().z());
    o.mesh = std::make_shared<TriangleMesh>(std::move(mesh));
    layout.scene.objects.push_back(std::move(o));
    layout.kinds.push_back(kind);
  }
  layout.look_at = layout.target_bounds.center();
  layout.workspace = tabletopWorkspace(p, layout.target_bounds);
  layout.scene.name = fmt::format("synth tabletop {} seed {}", p.object, p.seed);
  spdlog::debug("synth:tabletop {} seed {}: {} objects", p.object, p.seed, layout.scene.objects.size());
  return layout;
}

}  // namespace probgrasp::synth
