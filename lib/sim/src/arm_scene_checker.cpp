// Arm configurations against the simulated scene (path_planner.hpp): FCL capsules of the
// arm and hand against the objects' meshes and the table box; limits and self-collision
// from lib/robot.
#include <algorithm>
#include <cmath>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "probgrasp/robot/validity.hpp"
#include "probgrasp/sim/path_planner.hpp"

namespace probgrasp::sim {

struct ArmSceneChecker::Impl {
  const robot::RobotModel& m;
  robot::SelfCollisionChecker self;
  double margin_rad;
  struct Obstacle {
    std::unique_ptr<fcl::CollisionObjectd> object;
    Eigen::Vector3d centre;  // bounding sphere (culling)
    double radius;
  };
  std::vector<Obstacle> obstacles;
  struct Cap {
    int index;
    double radius;  // capsule radius + clearance
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
  };
  std::vector<Cap> caps;
  Impl(const robot::RobotModel& model, double margin) : m(model), self(model), margin_rad(margin) {}
};

namespace {
std::shared_ptr<fcl::CollisionGeometryd> meshGeometry(const TriangleMesh& mesh) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> v;
  v.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& p : mesh.vertices) v.push_back(p.cast<double>());
  std::vector<fcl::Triangle> t;
  t.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& f : mesh.triangles)
    t.emplace_back(static_cast<size_t>(f[0]), static_cast<size_t>(f[1]), static_cast<size_t>(f[2]));
  bvh->beginModel();
  bvh->addSubModel(v, t);
  bvh->endModel();
  return bvh;
}
}  // namespace

ArmSceneChecker::ArmSceneChecker(const robot::RobotModel& m, const std::vector<MeshObstacle>& obstacles,
                                 const Transform& T_W_table, const Eigen::Vector3d& table_size_m, double clearance_m,
                                 double limit_margin_rad)
    : impl_(std::make_unique<Impl>(m, limit_margin_rad)) {
  if (!(clearance_m >= 0)) throwUsageError("path_clearance_m", "must be >= 0");
  for (const MeshObstacle& o : obstacles) {
    if (!o.mesh || o.mesh->empty()) continue;
    const Eigen::AlignedBox3d b = o.mesh->bounds();
    impl_->obstacles.push_back({std::make_unique<fcl::CollisionObjectd>(meshGeometry(*o.mesh), o.T_W_O),
                                o.T_W_O * b.center(), 0.5 * b.diagonal().norm()});
  }
  if (table_size_m.minCoeff() > 0)
    impl_->obstacles.push_back(
        {std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(table_size_m), T_W_table),
         T_W_table.translation(), 0.5 * table_size_m.norm()});
  for (auto& o : impl_->obstacles) o.object->computeAABB();
  // Link 0 and 1 stand on the floor beside the table (the base frame is the world); every
  // capsule further out, the hand's included, is checked (as grasp's ArmEnvironment).
  for (int c = 0; c < static_cast<int>(m.capsules.size()); ++c) {
    const robot::Capsule& cap = m.capsules[static_cast<size_t>(c)];
    if (cap.frame < 2) continue;
    const double r = cap.radius_m + clearance_m;
    const double len = (cap.p1 - cap.p0).norm();
    std::shared_ptr<fcl::CollisionGeometryd> g;
    if (len < 1e-9)
      g = std::make_shared<fcl::Sphered>(r);
    else
      g = std::make_shared<fcl::Capsuled>(r, len);
    impl_->caps.push_back({c, r, g});
  }
}

ArmSceneChecker::~ArmSceneChecker() = default;

bool ArmSceneChecker::valid(const Eigen::VectorXd& q) const {
  ++checks_;
  const Impl& s = *impl_;
  if (robot::nearJointLimit(s.m, q, s.margin_rad)) return false;
  const robot::ChainPoses poses = robot::forwardKinematics(s.m, q);
  if (s.self.checkPairs(poses).colliding()) return false;
  for (const Impl::Cap& c : s.caps) {
    Eigen::Vector3d p0, p1;
    s.self.capsuleInBase(poses, c.index, p0, p1);
    // FCL's capsule is centred on its frame, along z.
    Transform T = Transform::Identity();
    T.translation() = 0.5 * (p0 + p1);
    const Eigen::Vector3d d = p1 - p0;
    if (d.norm() > 1e-9)
      T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    fcl::CollisionObjectd capsule(c.geometry, T);
    capsule.computeAABB();
    for (const Impl::Obstacle& o : s.obstacles) {
      if (robot::segmentSegmentDistance(p0, p1, o.centre, o.centre) > c.radius + o.radius) continue;
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      if (fcl::collide(&capsule, o.object.get(), request, result) > 0) return false;
    }
  }
  return true;
}

std::unique_ptr<ArmSceneChecker> sceneChecker(const robot::RobotModel& m, const SimScene& scene, const PathParams& p) {
  std::vector<MeshObstacle> obstacles;
  for (const SimObject& o : scene.objects) obstacles.push_back({o.mesh, o.T_W_O});
  return std::make_unique<ArmSceneChecker>(m, obstacles, scene.tablePose(), scene.tableSize(), p.clearance_m,
                                           p.limit_margin_rad);
}

}  // namespace probgrasp::sim
