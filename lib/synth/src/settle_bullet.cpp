// Bullet drop: parts as convex hulls of their meshes (a hull contains the mesh, so hulls
// that do not overlap imply meshes that do not), the bin as static boxes, a fixed time
// step. Bullet prefers bodies of 0.1-10 units, so the world is simulated at kScale units
// per metre (gravity scaled alike); contact margins are 0.2 mm.
#include <memory>

#include <spdlog/spdlog.h>

#include "probgrasp/core/error.hpp"
#include "settle.hpp"

#ifdef PROBGRASP_SYNTH_HAS_BULLET
#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>
#endif

namespace probgrasp::synth::detail {

#ifdef PROBGRASP_SYNTH_HAS_BULLET

bool bulletAvailable() { return true; }

namespace {

constexpr double kScale = 20.0;      // Bullet units per metre
constexpr double kMarginM = 0.0002;  // collision margin [m]

btVector3 toBt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x() * kScale), static_cast<btScalar>(v.y() * kScale),
                   static_cast<btScalar>(v.z() * kScale));
}

struct World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  ~World() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  btRigidBody* add(std::unique_ptr<btCollisionShape> shape, double mass, const btTransform& pose,
                   const BinSceneParams& p) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(static_cast<btScalar>(mass), inertia);
    states.push_back(std::make_unique<btDefaultMotionState>(pose));
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), states.back().get(), shape.get(),
                                                  inertia);
    info.m_friction = static_cast<btScalar>(p.friction);
    info.m_restitution = static_cast<btScalar>(p.restitution);
    info.m_linearDamping = 0.05f;
    info.m_angularDamping = 0.1f;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    shapes.push_back(std::move(shape));
    world.addRigidBody(bodies.back().get());
    return bodies.back().get();
  }

  void addStaticBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, const BinSceneParams& p) {
    auto shape = std::make_unique<btBoxShape>(toBt(half));
    shape->setMargin(static_cast<btScalar>(kMarginM * kScale));
    btTransform t;
    t.setIdentity();
    t.setOrigin(toBt(centre));
    add(std::move(shape), 0.0, t, p);
  }
};

std::unique_ptr<btConvexHullShape> hullOf(const TriangleMesh& mesh) {
  std::vector<double> pts;
  pts.reserve(mesh.vertices.size() * 3);
  for (const auto& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) pts.push_back(static_cast<double>(v[k]) * kScale);
  btConvexHullComputer hull;
  hull.compute(pts.data(), 3 * sizeof(double), static_cast<int>(mesh.vertices.size()), 0, 0);
  auto shape = std::make_unique<btConvexHullShape>();
  for (int i = 0; i < hull.vertices.size(); ++i) shape->addPoint(hull.vertices[i], false);
  shape->recalcLocalAabb();
  shape->setMargin(static_cast<btScalar>(kMarginM * kScale));
  return shape;
}

}  // namespace

std::vector<Transform> settleWithBullet(const std::vector<const TriangleMesh*>& meshes,
                                        const std::vector<Transform>& start, const BinSceneParams& p) {
  World w;
  w.world.setGravity(btVector3(0, 0, static_cast<btScalar>(-9.81 * kScale)));
  // The bin: floor and walls as boxes, thickened outwards and downwards (same inner faces)
  // so that fast small parts cannot tunnel through.
  const double ox = 0.5 * p.bin_outer_m.x(), oy = 0.5 * p.bin_outer_m.y(), top = p.bin_outer_m.z();
  const double wall = p.bin_wall_m, extra = 0.05;
  w.addStaticBox({0, 0, 0.5 * (wall - extra)}, {ox + extra, oy + extra, 0.5 * (wall + extra)}, p);
  const double wx = 0.5 * (wall + extra), hz = 0.5 * top;
  w.addStaticBox({ox - wall + wx, 0, hz}, {wx, oy + extra, hz}, p);
  w.addStaticBox({-(ox - wall + wx), 0, hz}, {wx, oy + extra, hz}, p);
  w.addStaticBox({0, oy - wall + wx, hz}, {ox + extra, wx, hz}, p);
  w.addStaticBox({0, -(oy - wall + wx), hz}, {ox + extra, wx, hz}, p);
  // A ground plane around the bin catches parts that fall over the rim.
  w.addStaticBox({0, 0, -extra - 0.05}, {1.0, 1.0, 0.05}, p);

  std::vector<btRigidBody*> parts;
  for (size_t i = 0; i < meshes.size(); ++i) {
    auto shape = hullOf(*meshes[i]);
    // Uniform density: mass proportional to volume (grams for a density of 1 g/cm^3).
    const double mass = std::max(1e-3, std::abs(meshes[i]->signedVolume()) * 1e6);
    const Eigen::Quaterniond q(start[i].linear());
    btTransform t;
    t.setOrigin(toBt(start[i].translation()));
    t.setRotation(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()), static_cast<btScalar>(q.z()),
                               static_cast<btScalar>(q.w())));
    const double radius = meshes[i]->bounds().sizes().minCoeff() * 0.5 * kScale;
    btRigidBody* body = w.add(std::move(shape), mass, t, p);
    body->setCcdMotionThreshold(static_cast<btScalar>(radius));
    body->setCcdSweptSphereRadius(static_cast<btScalar>(0.5 * radius));
    body->setRollingFriction(0.001f);
    parts.push_back(body);
  }

  // Integrate until every part has been at rest (speed below 2 mm/s and 0.1 rad/s) for
  // 0.25 s, at most settle_time_s. The test depends on the state only: deterministic.
  const int steps = static_cast<int>(std::ceil(p.settle_time_s / p.time_step_s));
  const int rest_steps = std::max(1, static_cast<int>(std::ceil(0.25 / p.time_step_s)));
  const btScalar dt = static_cast<btScalar>(p.time_step_s);
  const btScalar v_rest = static_cast<btScalar>(0.002 * kScale), w_rest = 0.1f;
  int at_rest = 0, s = 0;
  for (; s < steps && at_rest < rest_steps; ++s) {
    w.world.stepSimulation(dt, 1, dt);
    bool resting = true;
    for (const btRigidBody* b : parts)
      resting = resting && (!b->isActive() ||
                            (b->getLinearVelocity().length() < v_rest && b->getAngularVelocity().length() < w_rest));
    at_rest = resting ? at_rest + 1 : 0;
  }
  spdlog::debug("synth: Bullet settled {} parts in {} steps of {} s", parts.size(), s, p.time_step_s);

  std::vector<Transform> out;
  out.reserve(parts.size());
  for (const btRigidBody* b : parts) {
    const btTransform& t = b->getWorldTransform();
    const btQuaternion r = t.getRotation();
    Transform T = Transform::Identity();
    T.linear() = Eigen::Quaterniond(r.w(), r.x(), r.y(), r.z()).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z()) / kScale;
    out.push_back(T);
  }
  return out;
}

#else

bool bulletAvailable() { return false; }

std::vector<Transform> settleWithBullet(const std::vector<const TriangleMesh*>&, const std::vector<Transform>&,
                                        const BinSceneParams&) {
  throwUsageError("settle", "this build has no Bullet; use settle=reject");
}

#endif

}  // namespace probgrasp::synth::detail
