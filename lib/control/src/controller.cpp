#include "probgrasp/control/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "probgrasp/core/cpu_time.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"

namespace probgrasp::control {

std::string lawName(Law l) { return l == Law::kProposed ? "proposed" : "potential_field"; }

std::string outcomeName(Outcome o) {
  switch (o) {
    case Outcome::kReached:
      return "reached";
    case Outcome::kSelfCollision:
      return "self_collision";
    case Outcome::kLowManipulability:
      return "low_manipulability";
    case Outcome::kJointLimit:
      return "joint_limit";
    case Outcome::kStalled:
      return "stalled";
  }
  return "?";
}

double activation(double d, double d_thr) {
  if (!(d_thr > 0)) throwUsageError("ControllerParams::d_thr_rad", "must be > 0");
  if (d >= d_thr) return 1.0;
  const double x = (d_thr - d) / d_thr;
  if (x <= 0.0) return 1.0;  // guards of note 14 (1/x and 1/(1-x) blow up at the ends)
  if (x >= 1.0) return 0.0;
  return 0.5 - 0.5 * std::tanh(1.0 / (1.0 - x) - 1.0 / x);
}

Eigen::VectorXd repulsiveDirection(const Eigen::VectorXd& q, const std::vector<Eigen::VectorXd>& nb) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(q.size());
  if (nb.empty()) return g;
  double diff[16];
  for (const Eigen::VectorXd& qc : nb) {
    // -grad H_c (note 13); by hand rather than Eigen expressions: no temporary per neighbour.
    const int n = std::min<int>(static_cast<int>(qc.size()), 16);
    double r2 = 0;
    for (int j = 0; j < n; ++j) {
      diff[j] = q[j] - qc[j];
      r2 += diff[j] * diff[j];
    }
    const double r = std::max(std::sqrt(r2), 1e-6);
    const double w = 1.0 / (r * r * r);
    for (int j = 0; j < n; ++j) g[j] += diff[j] * w;
  }
  return g / static_cast<double>(nb.size());  // eq 87
}

Eigen::Vector3d attractiveLinear(const Eigen::Vector3d& camera, const ControllerParams& p) {
  const Eigen::Vector3d to_goal = p.goal_position - camera;
  const double dist = to_goal.norm();
  if (dist < 1e-9) return Eigen::Vector3d::Zero();
  const double speed = p.linear_speed_m_s * std::min(1.0, dist / std::max(p.slow_radius_m, 1e-9));
  Eigen::Vector3d v = speed * to_goal / dist;  // eq 81
  if (p.view_radius_m > 0) {
    const Eigen::Vector3d radial = camera - p.scan_target;
    const double r = radial.norm();
    if (r > 1e-9 && (camera + v * p.dt_s - p.scan_target).norm() < p.view_radius_m) {
      const Eigen::Vector3d u = radial / r;
      const double inward = v.dot(u);
      if (inward < 0) v -= inward * u;  // proj_S: keep the tangential part only
    }
  }
  return v;
}

Eigen::Vector3d lookAtAngular(const Eigen::Isometry3d& T_B_C, const Eigen::Vector3d& target) {
  const Eigen::Vector3d r_la(0, 0, 1);
  const Eigen::Vector3d t_c = T_B_C.inverse() * target;
  if (t_c.norm() < 1e-9) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d r_se = t_c.normalized();
  const Eigen::Vector3d axis = r_la.cross(r_se);
  const double s = axis.norm();
  const double angle = std::atan2(s, r_la.dot(r_se));
  if (s < 1e-12) return Eigen::Vector3d::Zero();
  return angle * axis / s;  // eq 82 (unit axis)
}

Eigen::MatrixXd reducedJacobian(const Eigen::MatrixXd& J, const Eigen::Matrix3d& R_B_C) {
  Eigen::MatrixXd Jr(5, J.cols());
  Jr.topRows(3) = J.topRows(3);
  Jr.bottomRows(2) = (R_B_C.transpose() * J.bottomRows(3)).topRows(2);
  return Jr;
}

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& J, double lambda) {
  const Eigen::MatrixXd A = J * J.transpose() + lambda * Eigen::MatrixXd::Identity(J.rows(), J.rows());
  return J.transpose() * A.ldlt().solve(Eigen::MatrixXd::Identity(J.rows(), J.rows()));
}

Eigen::MatrixXd mappedNullSpace(const Eigen::MatrixXd& J, int mapped, double lambda) {
  const int n = static_cast<int>(J.cols());
  mapped = std::clamp(mapped, 0, n);
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, n);
  if (mapped == 0) return N;
  const Eigen::MatrixXd Jm = J.leftCols(mapped);
  N.topLeftCorner(mapped, mapped) =
      Eigen::MatrixXd::Identity(mapped, mapped) - pseudoInverse(Jm, lambda) * Jm;  // note 12
  return N;
}

Controller::Controller(const robot::RobotModel& model, const robot::CollisionMap* map, ControllerParams p)
    : m_(model), map_(map), p_(std::move(p)) {
  cam_ = p_.camera_frame >= 0 ? p_.camera_frame : m_.frameId("camera");
  if (!(p_.dt_s > 0)) throwUsageError("ControllerParams::dt_s", "must be > 0");
  if (p_.alpha < 0 || p_.beta < 0) throwUsageError("ControllerParams::alpha/beta", "must be >= 0");
  if (map_ && p_.knn_cache > 0)
    cache_ = std::make_unique<robot::KnnCache>(*map_, std::max<size_t>(p_.k, 1), p_.knn_cache);
}

// k nearest map cells into idx_/dist_ (through the cache when on: exact either way).
// With the cache the query always asks for p_.k (a k = 1 request is its first entry).
void Controller::nearest(const Eigen::VectorXd& q, size_t k) {
  ++queries_;
  if (cache_)
    cache_->knn(q, idx_, dist_);
  else
    map_->knn(q, k, idx_, dist_);
}

StepInfo Controller::step(const Eigen::VectorXd& q) {
  const robot::ChainPoses P = robot::forwardKinematics(m_, q);
  const Eigen::Isometry3d& T = P.T_B_frame[static_cast<size_t>(cam_)];
  const Eigen::MatrixXd Jr = reducedJacobian(robot::jacobian(m_, P, cam_), T.linear());
  Eigen::Matrix<double, 5, 1> v;
  v.head<3>() = attractiveLinear(T.translation(), p_);
  v.tail<2>() = lookAtAngular(T, p_.scan_target).head<2>();
  const Eigen::MatrixXd Jp = pseudoInverse(Jr, p_.damping);
  StepInfo info;
  info.qdot = Jp * v;  // eq 83
  if (map_ && map_->size() > 0 && p_.alpha > 0) {
    nearest(q, p_.k);
    nb_.resize(idx_.size());
    const robot::GridSpec& grid = map_->grid();
    for (size_t i = 0; i < idx_.size(); ++i) {  // in place: no allocation once nb_ has grown
      const std::int8_t* c = map_->cell(idx_[i]);
      nb_[i].resize(robot::kMapDims);
      for (int j = 0; j < robot::kMapDims; ++j) nb_[i][j] = grid.lower[static_cast<size_t>(j)] + c[j] * grid.step;
    }
    info.nearest_rad = dist_.empty() ? 1e9 : dist_[0];
    const Eigen::VectorXd g = repulsiveDirection(q, nb_);
    if (p_.law == Law::kProposed) {
      const double a = activation(info.nearest_rad, p_.d_thr_rad);
      info.activation = a;
      const Eigen::MatrixXd N =
          mappedNullSpace(Jr, std::min<int>(static_cast<int>(q.size()), robot::kMapDims), p_.damping);
      info.qdot += p_.alpha * ((1.0 - a) * g + p_.beta * a * (N * g));  // eq 89, A = a I
    } else {
      info.qdot += p_.alpha * g;  // eq 90
    }
  } else if (map_ && map_->size() > 0) {
    nearest(q, 1);
    info.nearest_rad = dist_.empty() ? 1e9 : dist_[0];
  }
  return info;
}

Eigen::VectorXd limitVelocity(const Eigen::VectorXd& qdot, const Eigen::VectorXd& prev, const Eigen::VectorXd& vmax,
                              const Eigen::VectorXd& amax, double dt) {
  const Eigen::Index n = qdot.size();
  if (prev.size() != n || vmax.size() != n || amax.size() != n)
    throwUsageError("qdot", "velocity and limit vectors differ in size");
  // 1. The command scaled uniformly into the velocity box |u_i| <= vmax_i (direction kept).
  double scale = 1.0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::abs(qdot[i]) > vmax[i]) scale = std::min(scale, vmax[i] / std::abs(qdot[i]));
  const Eigen::VectorXd u = qdot * scale;
  // 2. The largest uniform step s in [0, 1] from prev toward u with |s (u_i - prev_i)| <=
  // amax_i dt on every joint. prev and u both lie in the (convex) box, so every point of
  // the segment does: both limits hold on every joint, and v = u when no joint is
  // acceleration-bound.
  double s = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double change = std::abs(u[i] - prev[i]);
    if (change > amax[i] * dt) s = std::min(s, amax[i] * dt / change);
  }
  Eigen::VectorXd v = prev + s * (u - prev);
  // A prev outside the box (not produced by this function) is pulled back into it.
  for (Eigen::Index i = 0; i < n; ++i) v[i] = std::clamp(v[i], -vmax[i], vmax[i]);
  return v;
}

Simulation simulate(const robot::RobotModel& m, Controller& c, const Eigen::VectorXd& q0, const SimulationParams& sp) {
  m.checkConfiguration(q0, "start");
  const ControllerParams& p = c.params();
  const int cam = p.camera_frame >= 0 ? p.camera_frame : m.frameId("camera");
  const robot::SelfCollisionChecker checker(m);
  const Eigen::VectorXd vmax = m.maxVelocity(), amax = m.maxAcceleration();
  Simulation s;
  Eigen::VectorXd q = q0, qd = Eigen::VectorXd::Zero(m.dof());
  const int max_steps = static_cast<int>(std::ceil(sp.max_time_s / p.dt_s));
  const int stall_steps = static_cast<int>(std::ceil(sp.stall_time_s / p.dt_s));
  int slow = 0;
  double total = 0;
  std::vector<double> cpu;
  cpu.reserve(static_cast<size_t>(std::min(max_steps, 1 << 20)));
  Eigen::Vector3d prev_cam = robot::framePose(m, q, cam).translation();
  s.outcome = Outcome::kStalled;
  for (int k = 0; k < max_steps; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    const StepInfo info = c.step(q);
    qd = limitVelocity(info.qdot, qd, vmax, amax, p.dt_s);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu.push_back(threadCpuSeconds() - c0);
    total += secs;
    s.max_step_seconds = std::max(s.max_step_seconds, secs);
    q += qd * p.dt_s;
    s.steps = k + 1;
    s.min_distance_rad = std::min(s.min_distance_rad, info.nearest_rad);
    const robot::ChainPoses P = robot::forwardKinematics(m, q);
    const Eigen::Isometry3d& T = P.T_B_frame[static_cast<size_t>(cam)];
    if (k % sp.record_every == 0) {
      s.t.push_back(k * p.dt_s);
      s.q.push_back(q);
      s.qdot.push_back(qd);
      s.camera.push_back(T.translation());
    }
    bool stop = true;
    if (checker.check(P).colliding())
      s.outcome = Outcome::kSelfCollision;
    else if (robot::jointLimitDistance(m, q) < 0)
      s.outcome = Outcome::kJointLimit;
    else if (robot::manipulability(robot::jacobian(m, P, m.flangeId())) < sp.min_manipulability)
      s.outcome = Outcome::kLowManipulability;
    else if ((T.translation() - p.goal_position).norm() < sp.goal_tolerance_m &&
             lookAtAngular(T, p.scan_target).norm() < sp.look_tolerance_rad)
      s.outcome = Outcome::kReached;
    else
      stop = false;
    if (stop) break;
    const double speed = (T.translation() - prev_cam).norm() / p.dt_s;
    prev_cam = T.translation();
    slow = speed < sp.stall_speed_m_s ? slow + 1 : 0;
    if (slow >= stall_steps) {
      s.outcome = Outcome::kStalled;
      break;
    }
  }
  s.mean_step_seconds = s.steps ? total / s.steps : 0;
  if (!cpu.empty()) {
    double sum = 0;
    for (double x : cpu) sum += x;
    s.mean_step_cpu_seconds = sum / static_cast<double>(cpu.size());
    std::sort(cpu.begin(), cpu.end());
    s.median_step_cpu_seconds = cpu[cpu.size() / 2];
    s.p99_step_cpu_seconds = cpu[cpu.size() * 99 / 100];  // the cache misses show here
    s.max_step_cpu_seconds = cpu.back();
  }
  s.knn_queries = c.knnQueries();
  s.knn_cache_hits = c.knnCacheHits();
  // Always keep the last state.
  s.t.push_back(s.steps * p.dt_s);
  s.q.push_back(q);
  s.qdot.push_back(qd);
  s.camera.push_back(robot::framePose(m, q, cam).translation());
  return s;
}

}  // namespace probgrasp::control
