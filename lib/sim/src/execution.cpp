// Grasp execution phases (execution.hpp): settle, approach, close, lift, hold.
#include "probgrasp/sim/execution.hpp"

#include <cmath>

#include <BulletDynamics/ConstraintSolver/btSliderConstraint.h>
#include <nlohmann/json.hpp>

#include "bullet_world.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::sim {
namespace {

using detail::BulletWorld;
using detail::kScale;

void requirePositive(double v, const std::string& source, const std::string& field) {
  if (!(v > 0) || !std::isfinite(v)) throwUsageError(field, source + ": must be a positive number");
}

// The scene's table and objects (at their current poses) in a new world.
void addScene(BulletWorld& w, const SimScene& scene, const PhysicsParams& p) {
  w.addStaticBox(scene.tablePose(), scene.tableSize(), p.table_friction);
  for (const SimObject& o : scene.objects) w.addObject(o, p.object_friction);
}

void simulate(BulletWorld& w, double duration_s, double dt, double& clock) {
  const int n = static_cast<int>(std::ceil(duration_s / dt - 1e-9));
  for (int i = 0; i < n; ++i) w.step(dt);
  clock += n * dt;
}

// The gripper boxes of `finger` (0 palm, +-1) in the TCP frame at opening 0.
std::vector<std::pair<Transform, Eigen::Vector3d>> boxesOf(const grasp::GripperModel& g, int finger) {
  std::vector<std::pair<Transform, Eigen::Vector3d>> out;
  for (const auto& b : g.boxesAt(0.0))
    if (b.finger == finger) out.emplace_back(b.T_tcp_box, b.size_m);
  return out;
}

Transform offsetY(double y) {
  Transform T = Transform::Identity();
  T.translation() = Eigen::Vector3d(0, y, 0);
  return T;
}

}  // namespace

FrictionCombine parseFrictionCombine(const std::string& name, const std::string& field) {
  if (name == "pair") return FrictionCombine::Pair;
  if (name == "product") return FrictionCombine::Product;
  throwUsageError(field, "expected pair or product, got '" + name + "'");
}

void PhysicsParams::validate(const std::string& source) const {
  for (const auto& [v, name] : std::vector<std::pair<double, std::string>>{{grip_force_n, "grip_force_n"},
                                                                           {finger_mass_kg, "finger_mass_kg"},
                                                                           {closing_speed_m_s, "closing_speed_m_s"},
                                                                           {close_time_s, "close_time_s"},
                                                                           {approach_speed_m_s, "approach_speed_m_s"},
                                                                           {lift_m, "lift_m"},
                                                                           {lift_speed_m_s, "lift_speed_m_s"},
                                                                           {time_step_s, "time_step_s"},
                                                                           {gravity_m_s2, "gravity_m_s2"}})
    requirePositive(v, source, name);
  for (const auto& [v, name] :
       std::vector<std::pair<double, std::string>>{{object_friction, "object_friction"},
                                                   {finger_friction, "finger_friction"},
                                                   {finger_pair_friction, "finger_pair_friction"},
                                                   {table_friction, "table_friction"},
                                                   {hold_s, "hold_s"},
                                                   {pre_grasp_distance_m, "pre_grasp_distance_m"},
                                                   {settle_time_s, "settle_time_s"}})
    if (!(v >= 0) || !std::isfinite(v)) throwUsageError(name, source + ": must be a non-negative number");
}

nlohmann::json toJson(const ExecutionResult& r) {
  return {{"success", r.success},
          {"reason", r.reason},
          {"contact_left", r.contact_left},
          {"contact_right", r.contact_right},
          {"target_rise_m", r.target_rise_m},
          {"final_opening_m", r.final_opening_m},
          {"approach_push_m", r.approach_push_m},
          {"simulated_s", r.simulated_s}};
}

std::vector<Transform> settleObjects(const SimScene& scene, const PhysicsParams& p, double settle_time_s) {
  BulletWorld w(p.gravity_m_s2);
  addScene(w, scene, p);
  double clock = 0;
  simulate(w, settle_time_s, p.time_step_s, clock);
  std::vector<Transform> poses;
  for (size_t i = 0; i < scene.objects.size(); ++i) poses.push_back(w.objectPose(i));
  return poses;
}

ExecutionResult executeGrasp(const SimScene& scene, const grasp::GripperModel& gripper, const Transform& T_W_tcp,
                             double opening_m, const PhysicsParams& p) {
  p.validate("physics");
  if (!(opening_m > 0) || opening_m > gripper.max_opening_m + 1e-12)
    throwUsageError(
        "opening", "must be in (0, " + std::to_string(gripper.max_opening_m) + "] m, got " + std::to_string(opening_m));
  if (scene.objects.empty()) throwUsageError("scene", "has no objects");
  ExecutionResult r;
  const double dt = p.time_step_s;
  BulletWorld w(p.gravity_m_s2);
  addScene(w, scene, p);
  btRigidBody* target = w.objectBody(static_cast<size_t>(scene.target));

  // The hand starts at the pre-grasp: back along the approach axis (+z_tcp).
  const Eigen::Vector3d approach = T_W_tcp.linear().col(2);
  auto handAt = [&](double back_m, double up_m) {
    Transform T = T_W_tcp;
    T.pretranslate(-back_m * approach + Eigen::Vector3d(0, 0, up_m));
    return T;
  };
  const Transform T_pre = handAt(p.pre_grasp_distance_m, 0);
  btRigidBody* palm = w.addBoxes(boxesOf(gripper, 0), T_pre, 0.0, p.finger_friction, true);
  btRigidBody* fingers[2];
  std::unique_ptr<btSliderConstraint> sliders[2];
  for (int s = 0; s < 2; ++s) {
    const int side = s == 0 ? 1 : -1;
    fingers[s] = w.addBoxes(boxesOf(gripper, side), T_pre * offsetY(side * opening_m / 2), p.finger_mass_kg,
                            p.finger_friction, false);
    if (p.friction_combine == FrictionCombine::Pair) BulletWorld::setPairFriction(fingers[s], p.finger_pair_friction);
    // Slider axis = the frames' x: turned onto the finger's outward y (+y or -y).
    Transform frame = Transform::Identity();
    frame.linear() = Eigen::AngleAxisd(side * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // The same frame in the finger's body frame, which starts at +-opening/2: the slider's
    // linear position is the finger's half opening.
    sliders[s] =
        std::make_unique<btSliderConstraint>(*palm, *fingers[s], detail::toBt(frame), detail::toBt(frame), true);
    btSliderConstraint& c = *sliders[s];
    c.setLowerLinLimit(static_cast<btScalar>(-0.001 * kScale));
    c.setUpperLinLimit(static_cast<btScalar>(gripper.max_opening_m / 2 * kScale));
    c.setLowerAngLimit(0);
    c.setUpperAngLimit(0);
    c.setPoweredLinMotor(true);
    c.setTargetLinMotorVelocity(0);
    c.setMaxLinMotorForce(static_cast<btScalar>(100.0 * kScale));  // held open
    w.world().addConstraint(&c, true);
  }

  double clock = 0;
  simulate(w, p.settle_time_s, dt, clock);
  // Collision at the pre-grasp: a hand part already pressing into something.
  bool blocked = false;
  for (size_t i = 0; i < scene.objects.size(); ++i)
    for (btRigidBody* part : {palm, fingers[0], fingers[1]})
      if (w.touching(part, w.objectBody(i), 0.0)) blocked = true;
  if (blocked) {
    r.reason = "collision-at-pre-grasp";
    r.simulated_s = clock;
  }

  const Eigen::Vector3d c_pre = detail::fromBt(target->getCenterOfMassPosition());
  // Approach: straight along the approach axis.
  const int n_approach = static_cast<int>(std::ceil(p.pre_grasp_distance_m / (p.approach_speed_m_s * dt)));
  for (int i = 1; i <= n_approach && !blocked; ++i) {
    BulletWorld::moveKinematic(palm, handAt(p.pre_grasp_distance_m * (1.0 - double(i) / n_approach), 0));
    w.step(dt);
    clock += dt;
  }
  r.approach_push_m = (detail::fromBt(target->getCenterOfMassPosition()) - c_pre).head<2>().norm();
  // Close with the grip force.
  for (auto& c : sliders) {
    c->setTargetLinMotorVelocity(static_cast<btScalar>(-p.closing_speed_m_s * kScale));
    c->setMaxLinMotorForce(static_cast<btScalar>(p.grip_force_n * kScale));
  }
  if (!blocked) simulate(w, p.close_time_s, dt, clock);
  const double z0 = detail::fromBt(target->getCenterOfMassPosition()).z();
  // Lift straight up, then hold.
  const int n_lift = static_cast<int>(std::ceil(p.lift_m / (p.lift_speed_m_s * dt)));
  for (int i = 1; i <= n_lift && !blocked; ++i) {
    BulletWorld::moveKinematic(palm, handAt(0, p.lift_m * double(i) / n_lift));
    w.step(dt);
    clock += dt;
  }
  if (!blocked) simulate(w, p.hold_s, dt, clock);

  r.simulated_s = clock;
  r.target_rise_m = detail::fromBt(target->getCenterOfMassPosition()).z() - z0;
  r.final_opening_m = (sliders[0]->getLinearPos() + sliders[1]->getLinearPos()) / kScale;
  r.contact_left = w.touching(fingers[0], target);
  r.contact_right = w.touching(fingers[1], target);
  if (!blocked) {
    r.success = r.target_rise_m >= 0.5 * p.lift_m && r.contact_left && r.contact_right;
    r.reason = r.success ? "held" : (r.contact_left || r.contact_right ? "slipped" : "dropped");
  }
  for (auto& c : sliders) w.world().removeConstraint(c.get());
  return r;
}

}  // namespace probgrasp::sim
