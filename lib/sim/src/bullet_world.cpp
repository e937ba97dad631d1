#include "bullet_world.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <BulletCollision/CollisionDispatch/btManifoldResult.h>

#include <algorithm>
#include <mutex>

#include <Eigen/Eigenvalues>

namespace probgrasp::sim::detail {
namespace {

// Bodies whose own friction is the coefficient of their contacts carry this user index.
constexpr int kPairFrictionMarker = 0x5041;  // "PA"

// Bullet's combine rule (btManifoldResult::calculateCombinedFriction: the product, clamped
// to +-10), except for a contact of exactly one marked body, which takes the marked body's
// coefficient. Stateless, so one process-wide callback serves every world and thread;
// worlds without marked bodies (synth's settling) see Bullet's default rule unchanged.
btScalar combinedFriction(const btCollisionObject* a, const btCollisionObject* b) {
  const bool ma = a->getUserIndex2() == kPairFrictionMarker, mb = b->getUserIndex2() == kPairFrictionMarker;
  if (ma != mb) return (ma ? a : b)->getFriction();
  constexpr btScalar kMaxFriction = 10;
  return std::clamp(a->getFriction() * b->getFriction(), -kMaxFriction, kMaxFriction);
}

void installFrictionRule() {
  static std::once_flag once;
  std::call_once(once, [] { gCalculateCombinedFrictionCallback = &combinedFriction; });
}

}  // namespace

btVector3 toBt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x() * kScale), static_cast<btScalar>(v.y() * kScale),
                   static_cast<btScalar>(v.z() * kScale));
}
Eigen::Vector3d fromBt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()) / kScale; }

btTransform toBt(const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  btTransform t;
  t.setRotation(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()), static_cast<btScalar>(q.z()),
                             static_cast<btScalar>(q.w())));
  t.setOrigin(toBt(Eigen::Vector3d(T.translation())));
  return t;
}

Transform fromBt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Transform T = Transform::Identity();
  T.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  T.translation() = fromBt(t.getOrigin());
  return T;
}

BulletWorld::BulletWorld(double gravity_m_s2)
    : config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btSequentialImpulseConstraintSolver>()),
      world_(std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                       config_.get())) {
  installFrictionRule();
  world_->setGravity(btVector3(0, 0, static_cast<btScalar>(-gravity_m_s2 * kScale)));
  world_->getSolverInfo().m_numIterations = 50;
}

BulletWorld::~BulletWorld() {
  for (int i = world_->getNumConstraints() - 1; i >= 0; --i) world_->removeConstraint(world_->getConstraint(i));
  for (auto& b : bodies_) world_->removeRigidBody(b.get());
}

btRigidBody* BulletWorld::addBody(std::unique_ptr<btCollisionShape> shape, double mass, const btVector3& inertia,
                                  const btTransform& pose, double friction) {
  states_.push_back(std::make_unique<btDefaultMotionState>(pose));
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), states_.back().get(), shape.get(),
                                                inertia);
  info.m_friction = static_cast<btScalar>(friction);
  info.m_rollingFriction = 0;
  info.m_restitution = 0;
  info.m_linearDamping = 0.04f;
  info.m_angularDamping = 0.04f;
  bodies_.push_back(std::make_unique<btRigidBody>(info));
  shapes_.push_back(std::move(shape));
  btRigidBody* b = bodies_.back().get();
  b->setActivationState(DISABLE_DEACTIVATION);
  world_->addRigidBody(b);
  return b;
}

btRigidBody* BulletWorld::addStaticBox(const Transform& T_W_box, const Eigen::Vector3d& size_m, double friction) {
  auto shape = std::make_unique<btBoxShape>(toBt(Eigen::Vector3d(0.5 * size_m)));
  shape->setMargin(static_cast<btScalar>(kMarginM * kScale));
  return addBody(std::move(shape), 0.0, btVector3(0, 0, 0), toBt(T_W_box), friction);
}

btRigidBody* BulletWorld::addObject(const SimObject& o, double friction) {
  // Principal frame B: origin at the centre of mass, axes the inertia's eigenvectors
  // (right-handed), so Bullet's diagonal inertia is exact.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(o.inertia_kg_m2);
  Eigen::Matrix3d R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  Transform T_O_B = Transform::Identity();
  T_O_B.linear() = R;
  T_O_B.translation() = o.com_O_m;
  const Transform T_B_O = T_O_B.inverse();

  // One convex hull per collision part (the VHACD decomposition), or of the whole mesh.
  auto hullOf = [&](const std::vector<Eigen::Vector3d>& vertices_O) {
    std::vector<double> pts;
    pts.reserve(vertices_O.size() * 3);
    for (const Eigen::Vector3d& v : vertices_O) {
      const Eigen::Vector3d q = T_B_O * v;
      for (int k = 0; k < 3; ++k) pts.push_back(q[k] * kScale);
    }
    btConvexHullComputer hull;
    hull.compute(pts.data(), 3 * sizeof(double), static_cast<int>(vertices_O.size()), 0, 0);
    auto shape = std::make_unique<btConvexHullShape>();
    for (int i = 0; i < hull.vertices.size(); ++i) shape->addPoint(hull.vertices[i], false);
    shape->recalcLocalAabb();
    shape->setMargin(static_cast<btScalar>(kMarginM * kScale));
    return shape;
  };
  std::unique_ptr<btCollisionShape> shape;
  if (o.collision_parts_O.empty()) {
    std::vector<Eigen::Vector3d> all;
    all.reserve(o.mesh->vertices.size());
    for (const auto& v : o.mesh->vertices) all.push_back(v.cast<double>());
    shape = hullOf(all);
  } else {
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& part : o.collision_parts_O) {
      std::unique_ptr<btConvexHullShape> h = hullOf(part);
      compound->addChildShape(btTransform::getIdentity(), h.get());
      shapes_.push_back(std::move(h));
    }
    shape = std::move(compound);
  }
  const Eigen::Vector3d inertia = eig.eigenvalues() * kScale * kScale;
  btRigidBody* b = addBody(std::move(shape), o.mass_kg,
                           btVector3(static_cast<btScalar>(inertia.x()), static_cast<btScalar>(inertia.y()),
                                     static_cast<btScalar>(inertia.z())),
                           toBt(Transform(o.T_W_O * T_O_B)), friction);
  objects_.push_back({b, T_B_O});
  return b;
}

btRigidBody* BulletWorld::addBoxes(const std::vector<std::pair<Transform, Eigen::Vector3d>>& boxes,
                                   const Transform& T_W_body, double mass_kg, double friction, bool kinematic) {
  auto compound = std::make_unique<btCompoundShape>();
  for (const auto& [T, size] : boxes) {
    auto box = std::make_unique<btBoxShape>(toBt(Eigen::Vector3d(0.5 * size)));
    box->setMargin(static_cast<btScalar>(kMarginM * kScale));
    compound->addChildShape(toBt(T), box.get());
    shapes_.push_back(std::move(box));
  }
  btVector3 inertia(0, 0, 0);
  if (!kinematic) compound->calculateLocalInertia(static_cast<btScalar>(mass_kg), inertia);
  btRigidBody* b = addBody(std::move(compound), kinematic ? 0.0 : mass_kg, inertia, toBt(T_W_body), friction);
  if (kinematic) b->setCollisionFlags(b->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  return b;
}

void BulletWorld::setPairFriction(btRigidBody* body, double coefficient) {
  body->setFriction(static_cast<btScalar>(coefficient));
  body->setUserIndex2(kPairFrictionMarker);
}

Transform BulletWorld::objectPose(size_t i) const {
  const auto& e = objects_.at(i);
  return fromBt(e.body->getWorldTransform()) * e.T_B_O;
}

void BulletWorld::step(double dt_s) {
  world_->stepSimulation(static_cast<btScalar>(dt_s), 1, static_cast<btScalar>(dt_s));
}

bool BulletWorld::touching(const btRigidBody* a, const btRigidBody* b, double tol_m) const {
  const int n = dispatcher_->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher_->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == a && m->getBody1() == b) || (m->getBody0() == b && m->getBody1() == a);
    if (!pair) continue;
    for (int c = 0; c < m->getNumContacts(); ++c)
      if (m->getContactPoint(c).getDistance() < tol_m * kScale) return true;
  }
  return false;
}

void BulletWorld::moveKinematic(btRigidBody* body, const Transform& T_W_body) {
  body->getMotionState()->setWorldTransform(toBt(T_W_body));
}

}  // namespace probgrasp::sim::detail
