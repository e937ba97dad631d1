#pragma once
// A Bullet dynamics world in SI units at the interface: lengths are simulated at kScale
// units per metre (Bullet prefers bodies of 0.1-10 units; 5 cm objects would be below its
// default margins), so forces scale by kScale, inertia by kScale^2. Single-threaded,
// fixed time step: deterministic.
#include <memory>
#include <vector>

#include <btBulletDynamicsCommon.h>

#include "probgrasp/core/transform.hpp"
#include "probgrasp/core/triangle_mesh.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim::detail {

constexpr double kScale = 10.0;      // Bullet units per metre
constexpr double kMarginM = 0.0005;  // collision margin [m]

btVector3 toBt(const Eigen::Vector3d& v);
Eigen::Vector3d fromBt(const btVector3& v);
btTransform toBt(const Transform& T);
Transform fromBt(const btTransform& t);

class BulletWorld {
 public:
  explicit BulletWorld(double gravity_m_s2);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  btDiscreteDynamicsWorld& world() { return *world_; }
  /// Static box (table) of full size `size_m` centred at `T_W_box`.
  btRigidBody* addStaticBox(const Transform& T_W_box, const Eigen::Vector3d& size_m, double friction);
  /// Dynamic object: convex hull of its mesh, body frame at the centre of mass on the
  /// inertia's principal axes. objectPose() maps back to T_W_O.
  btRigidBody* addObject(const SimObject& o, double friction);
  /// Marks `body` so that its friction is the coefficient of each of its contacts (with any
  /// unmarked body) instead of Bullet's product of the two (PhysicsParams::Pair).
  static void setPairFriction(btRigidBody* body, double coefficient);
  /// Compound of boxes (TCP-frame boxes relative to the body frame); mass 0 = kinematic.
  btRigidBody* addBoxes(const std::vector<std::pair<Transform, Eigen::Vector3d>>& boxes, const Transform& T_W_body,
                        double mass_kg, double friction, bool kinematic);
  Transform objectPose(size_t i) const;  ///< T_W_O of the i-th addObject
  btRigidBody* objectBody(size_t i) const { return objects_.at(i).body; }
  void step(double dt_s);
  /// Whether a and b have a contact point with distance below `tol_m`.
  bool touching(const btRigidBody* a, const btRigidBody* b, double tol_m = 0.002) const;
  /// Sets a kinematic body's pose for the next step (Bullet derives its velocity).
  static void moveKinematic(btRigidBody* body, const Transform& T_W_body);

 private:
  struct ObjectEntry {
    btRigidBody* body;
    Transform T_B_O;  // object frame in the body (centre-of-mass, principal) frame
  };
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMotionState>> states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  std::vector<ObjectEntry> objects_;
  btRigidBody* addBody(std::unique_ptr<btCollisionShape> shape, double mass, const btVector3& inertia,
                       const btTransform& pose, double friction);
};

}  // namespace probgrasp::sim::detail
