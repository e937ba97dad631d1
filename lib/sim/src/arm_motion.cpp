// The arm of the closed loop (arm_motion.hpp): controller, limits, forward kinematics.
#include "probgrasp/sim/arm_motion.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/look_at.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::sim {

control::ControllerParams ArmParams::controller(double dt_s, double linear_speed_m_s) const {
  control::ControllerParams c;
  c.law = control::Law::kProposed;
  c.alpha = alpha;
  c.beta = beta;
  c.d_thr_rad = d_thr_rad;
  c.k = static_cast<size_t>(knn_k);
  c.dt_s = dt_s;
  c.linear_speed_m_s = linear_speed_m_s;
  return c;
}

void ArmParams::validate(const std::string& source) const {
  if (!(alpha >= 0) || !(beta >= 0)) throwUsageError("alpha/beta", source + ": must be >= 0");
  if (!(d_thr_rad > 0)) throwUsageError("d_thr_rad", source + ": must be > 0");
  if (knn_k < 1) throwUsageError("knn_k", source + ": must be >= 1");
  if (!(goal_tolerance_m > 0)) throwUsageError("goal_tolerance_m", source + ": must be > 0");
  if (start_rolls < 1) throwUsageError("start_rolls", source + ": must be >= 1");
  if (!(start_ik_budget_s > 0)) throwUsageError("start_ik_budget_s", source + ": must be > 0");
  if (!(start_max_retreat_m >= 0)) throwUsageError("start_max_retreat_m", source + ": must be >= 0");
  if (!(start_max_tilt_deg >= 0 && start_max_tilt_deg < 90))
    throwUsageError("start_max_tilt_deg", source + ": must be in [0, 90) deg");
  if (!(collision_map_step_deg > 0)) throwUsageError("collision_map_step_deg", source + ": must be > 0");
  path.validate(source);
}

Eigen::VectorXd limitToPositions(const Eigen::VectorXd& qdot, const Eigen::VectorXd& q, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const Eigen::VectorXd& amax, double dt) {
  Eigen::VectorXd v = qdot;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    // The braking bound: from speed v the joint stops within v^2 / (2 a).
    const double up = std::max(0.0, upper[i] - q[i]), down = std::max(0.0, q[i] - lower[i]);
    const double v_up = std::min(std::sqrt(2.0 * amax[i] * up), up / dt);
    const double v_down = std::min(std::sqrt(2.0 * amax[i] * down), down / dt);
    v[i] = std::clamp(v[i], -v_down, v_up);
  }
  return v;
}

ArmMotion::ArmMotion(const robot::RobotModel& m, const robot::CollisionMap* map, const control::ControllerParams& p,
                     const Eigen::VectorXd& q0)
    : m_(m),
      controller_(m, map, p),
      has_map_(map && map->size() > 0),
      q0_(q0),
      q_(q0),
      qd_(Eigen::VectorXd::Zero(m.dof())) {
  m.checkConfiguration(q0, "q0");
  cam_ = p.camera_frame >= 0 ? p.camera_frame : m.frameId("camera");
  lower_ = m.lower();
  upper_ = m.upper();
  vmax_ = m.maxVelocity();
  amax_ = m.maxAcceleration();
  T_W_C_ = robot::framePose(m, q_, cam_);
}

void ArmMotion::step(const Eigen::Vector3d& goal, const Eigen::Vector3d& target, double view_radius_m, double dt) {
  if (!(dt > 0) || dt > controller_.params().dt_s + 1e-12) throwUsageError("dt", "must be in (0, the control period]");
  controller_.setTargets(goal, target, view_radius_m);
  const control::StepInfo info = controller_.step(q_);  // eq 83 + eq 89
  // The position bound first (a per-joint clip of the command), then the velocity and
  // acceleration limits (uniform scaling, direction kept): those two hold exactly on every
  // step. The braking bound shrinks by about a dt per period, so the ramp down keeps up with
  // it; a joint that still reaches its limit (round-off, or another joint's acceleration
  // bound slowing the uniform ramp) is held there and counted.
  const Eigen::VectorXd clipped = limitToPositions(info.qdot, q_, lower_, upper_, amax_, dt);
  const Eigen::VectorXd limited = control::limitVelocity(clipped, qd_, vmax_, amax_, dt);
  ++stats_.steps;
  if ((clipped - info.qdot).cwiseAbs().maxCoeff() > 0) ++stats_.position_bound;
  if ((limited - clipped).cwiseAbs().maxCoeff() > 1e-12) ++stats_.velocity_or_acceleration_bound;
  qd_ = limited;
  const Eigen::VectorXd next = q_ + qd_ * dt;
  q_ = next.cwiseMax(lower_).cwiseMin(upper_);
  if (q_ != next) ++stats_.position_held;
  stats_.min_limit_distance_rad = std::min(stats_.min_limit_distance_rad, robot::jointLimitDistance(m_, q_));
  if (has_map_) stats_.min_map_distance_rad = std::min(stats_.min_map_distance_rad, info.nearest_rad);
  T_W_C_ = robot::framePose(m_, q_, cam_);
}

nlohmann::json toJson(const ArmMotion& a) {
  auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  const ArmLimitStats& s = a.stats();
  return {{"start_q_rad", vec(a.startQ())},
          {"stop_q_rad", vec(a.q())},
          {"control_steps", s.steps},
          {"velocity_or_acceleration_bound_steps", s.velocity_or_acceleration_bound},
          {"position_bound_steps", s.position_bound},
          {"position_held_steps", s.position_held},
          {"min_limit_distance_rad", s.min_limit_distance_rad},
          {"min_map_distance_rad", a.hasMap() ? nlohmann::json(s.min_map_distance_rad) : nlohmann::json(nullptr)}};
}

std::optional<Eigen::VectorXd> cameraConfiguration(const robot::RobotModel& m, const Transform& T_W_C,
                                                   const robot::CollisionMapParams& validity, std::uint64_t seed,
                                                   int rolls, double ik_budget_s) {
  robot::IkParams ik;
  ik.frame_id = m.frameId("camera");
  ik.time_budget_s = ik_budget_s;
  ik.cpu_time_budget = true;
  // The arm is redundant: the first IK solution may sit near a joint limit where another
  // one does not, so every roll is tried from the ready pose and from random seeds.
  constexpr int kSeedsPerRoll = 2;
  Rng rng = makeRng(seed, 0);
  std::vector<Eigen::VectorXd> seeds{m.ready};
  for (int s = 1; s < kSeedsPerRoll; ++s) seeds.push_back(robot::randomConfiguration(m, rng));
  for (const Eigen::VectorXd& q_seed : seeds)
    for (int k = 0; k < std::max(rolls, 1); ++k) {
      // Rolls 0, +1, -1, +2, ... steps of 2 pi / rolls about the optical axis.
      const int i = (k + 1) / 2 * (k % 2 ? 1 : -1);
      const Transform T = T_W_C * Eigen::AngleAxisd(2 * M_PI * i / std::max(rolls, 1), Eigen::Vector3d::UnitZ());
      ik.seed = seed + static_cast<std::uint64_t>(k);
      const robot::IkResult r = robot::solveIk(m, T, q_seed, ik);
      if (r.ok && robot::solutionInvalidityReasons(m, validity, r.q) == 0) return r.q;
    }
  return std::nullopt;
}

std::optional<ArmStart> armStart(const robot::RobotModel& m, const Transform& T_W_C_requested,
                                 const Eigen::Vector3d& centre, const robot::CollisionMapParams& validity,
                                 const ArmParams& p, std::uint64_t seed) {
  const Eigen::Vector3d rel = T_W_C_requested.translation() - centre;
  const double r0 = rel.norm();
  // Tilt about the horizontal axis perpendicular to the view's vertical plane (the polar
  // angle of the view sphere); straight above, about world x.
  Eigen::Vector3d axis = rel.cross(Eigen::Vector3d::UnitZ());
  axis = axis.norm() > 1e-9 ? axis.normalized() : Eigen::Vector3d::UnitX();
  struct Candidate {
    double retreat, tilt_deg;
  };
  std::vector<Candidate> cands;
  for (double dr = 0; dr <= p.start_max_retreat_m + 1e-9; dr += 0.05)
    for (double t = 0; t <= p.start_max_tilt_deg + 1e-9; t += 10.0) {
      cands.push_back({dr, t});
      if (t > 0) cands.push_back({dr, -t});
    }
  std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
    return std::hypot(a.retreat / 0.05, a.tilt_deg / 10.0) < std::hypot(b.retreat / 0.05, b.tilt_deg / 10.0);
  });
  for (const Candidate& c : cands) {
    const Eigen::Vector3d dir =
        Eigen::AngleAxisd(-c.tilt_deg * M_PI / 180.0, axis) * (rel / r0);  // +tilt: larger polar angle
    const Eigen::Vector3d eye = centre + (r0 + c.retreat) * dir;
    const Transform T = c.retreat == 0 && c.tilt_deg == 0 ? T_W_C_requested : lookAt(eye, centre);
    const auto q = cameraConfiguration(m, T, validity, seed, p.start_rolls, p.start_ik_budget_s);
    if (q) return ArmStart{*q, robot::framePose(m, *q, m.frameId("camera")), c.retreat, c.tilt_deg};
  }
  return std::nullopt;
}

}  // namespace probgrasp::sim
