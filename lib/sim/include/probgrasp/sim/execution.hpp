#pragma once
// Grasp execution in Bullet (thesis 5.4): the open Panda hand at the pre-grasp on the
// approach axis, a straight approach to the grasp, the two fingers closed with a constant
// force, a lift and a hold. The hand (palm boxes of the gripper model) is a kinematic
// body moved along that path (the arm is simulated kinematically by the loop); each
// finger is a dynamic body on a prismatic (slider) constraint to the hand, driven by a
// velocity motor whose force is capped at the grip force, so the closed fingers press
// with exactly that force. Objects are convex hulls of their meshes with their mass,
// centre of mass and inertia; the table is a static box.
//
// Friction at a finger contact (README "Friction"): by default (`FrictionCombine::Pair`)
// its coefficient is `finger_pair_friction`, tan(25 deg) = 0.466, the friction the
// planner's cone assumes (Table 9's critical ramp angle); every other contact combines
// as Bullet's (and PyBullet's) product. `FrictionCombine::Product` is the literal PyBullet
// set-up of thesis 5.4: object 0.2 x finger 0.5 = 0.1 at a finger (a 5.7 deg cone).
//
// Success (thesis: "lifted by 10 cm"): after the lift and the hold the target rose by at
// least half the lift and touches both fingers.
//
// Beside the physics, an analytic check of the same grasp on the true geometry: rays from
// the two finger pads along the closing axis must hit the target first (both contacts on
// it), the true face normals there must lie inside the friction cone of the combined
// coefficient, and the hand at the pre-grasp opening must not collide (no point of the
// objects' surfaces, sampled at 3 mm, inside a hand box; no hand box below the table top).
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim {

/// How the coefficient of a finger contact is formed.
enum class FrictionCombine {
  Pair,     ///< finger_pair_friction: the coefficient of the finger/object pair itself
  Product,  ///< Bullet's default: object_friction x finger_friction
};
/// "pair" | "product"; UsageError naming `field` otherwise.
FrictionCombine parseFrictionCombine(const std::string& name, const std::string& field);

struct PhysicsParams {
  double object_friction = 0.2;  ///< lateral friction of objects (thesis 5.4) [1]
  double finger_friction = 0.5;  ///< lateral friction of the fingers (Product) [1]
  FrictionCombine friction_combine = FrictionCombine::Pair;
  /// Coefficient at a finger contact (Pair): tan(25 deg), Table 9's critical ramp angle,
  /// the planner's friction cone [1].
  double finger_pair_friction = 0.46630765815499858;
  double table_friction = 0.5;  ///< [1]
  double grip_force_n = 10.0;   ///< Table 9 [N]
  double finger_mass_kg = 0.05;
  double closing_speed_m_s = 0.05;     ///< finger motor target speed [m/s]
  double close_time_s = 1.0;           ///< time allowed for closing [s]
  double pre_grasp_distance_m = 0.10;  ///< pre-grasp on the approach axis before the grasp [m]
  double approach_speed_m_s = 0.10;
  double lift_m = 0.10;  ///< thesis: lifted by 10 cm
  double lift_speed_m_s = 0.10;
  double hold_s = 1.0;
  /// Bullet step [s]. PyBullet's 1/240 s lets a held 0.1 kg box creep out of the fingers at
  /// friction 0.1 (and a stronger grip makes it worse); 0.5 ms holds it (README).
  double time_step_s = 0.0005;
  double gravity_m_s2 = 9.81;
  double settle_time_s = 0.3;  ///< before the hand arrives [s]
  /// The coefficient at a finger/object contact (pair, or Bullet's product).
  double fingerContactFriction() const {
    return friction_combine == FrictionCombine::Pair ? finger_pair_friction : object_friction * finger_friction;
  }
  void validate(const std::string& source) const;
};

struct ExecutionResult {
  bool success = false;
  bool contact_left = false, contact_right = false;  ///< target touches the finger after the hold
  double target_rise_m = 0;                          ///< centre-of-mass height gain after lift and hold
  double final_opening_m = 0;                        ///< finger separation after the hold
  /// Horizontal displacement of the target's centre of mass while the hand approached
  /// (pre-grasp to grasp, before closing): a push by the hand shows here.
  double approach_push_m = 0;
  double simulated_s = 0;
  std::string reason;  ///< "held" | "dropped" | "slipped" | "collision-at-pre-grasp"
};
nlohmann::json toJson(const ExecutionResult& r);

/// Executes the grasp T_W_tcp (gripper TCP frame, gripper.hpp) starting open at
/// `opening_m` on the scene's objects (the current poses) and table. Deterministic.
/// Throws UsageError for an opening outside (0, max_opening] or bad parameters.
ExecutionResult executeGrasp(const SimScene& scene, const grasp::GripperModel& gripper, const Transform& T_W_tcp,
                             double opening_m, const PhysicsParams& p);

/// Settles the objects on the table (Bullet, p.settle_time_s of the scene params):
/// returns the resting poses in the objects' order.
std::vector<Transform> settleObjects(const SimScene& scene, const PhysicsParams& p, double settle_time_s);

struct AnalyticCheck {
  bool contacts_on_target = false;
  bool normals_in_cone = false;
  bool collision_free = false;
  bool ok() const { return contacts_on_target && normals_in_cone && collision_free; }
  double angle_deg[2] = {0, 0};  ///< normal vs closing axis at the +y and -y contact
  Eigen::Vector3d contact[2];
};
nlohmann::json toJson(const AnalyticCheck& c);

AnalyticCheck analyticGraspCheck(const SimScene& scene, const grasp::GripperModel& gripper, const Transform& T_W_tcp,
                                 double opening_m, double friction);

}  // namespace probgrasp::sim
