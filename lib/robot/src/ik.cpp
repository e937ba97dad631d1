#include "probgrasp/robot/ik.hpp"

#include <array>
#include <chrono>
#include <cmath>

#include <nlopt.hpp>

#include "probgrasp/core/cpu_time.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/kinematics.hpp"

namespace probgrasp::robot {
namespace {
using Clock = std::chrono::steady_clock;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Jac = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 16>;  // no heap for <= 16 joints
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>;

// Wall-clock (default) or this thread's CPU time, in seconds since construction.
class BudgetClock {
 public:
  explicit BudgetClock(bool cpu) : cpu_(cpu), wall0_(Clock::now()), cpu0_(cpuNow()) {}
  double elapsed() const {
    return cpu_ ? cpuNow() - cpu0_ : std::chrono::duration<double>(Clock::now() - wall0_).count();
  }
  double wallElapsed() const { return std::chrono::duration<double>(Clock::now() - wall0_).count(); }

 private:
  static double cpuNow() { return threadCpuSeconds(); }
  bool cpu_;
  Clock::time_point wall0_;
  double cpu0_;
};

struct Problem {
  const RobotModel& m;
  const Eigen::Isometry3d& target;
  int frame;
  ChainPoses poses;
  Eigen::VectorXd lo, hi;
};

bool converged(const Vec6& e, const IkParams& p) {
  return e.head<3>().norm() <= p.tol_position_m && e.tail<3>().norm() <= p.tol_rotation_rad;
}

// Same geometric Jacobian as kinematics.hpp's (columns z_i x (p - o_i), z_i), fixed-size storage.
void jacobianInto(const Problem& pr, Jac& J) {
  const int n = pr.m.dof();
  const int moving = pr.frame > n ? n : pr.frame;
  const Eigen::Vector3d p = pr.poses.T_B_frame[static_cast<size_t>(pr.frame)].translation();
  J.setZero(6, n);
  for (int i = 0; i < moving; ++i) {
    const Eigen::Vector3d& z = pr.poses.axis_B[static_cast<size_t>(i)];
    J.block<3, 1>(0, i) = z.cross(p - pr.poses.origin_B[static_cast<size_t>(i)]);
    J.block<3, 1>(3, i) = z;
  }
}

Vec6 errorAt(Problem& pr, const Eigen::VectorXd& q) {
  forwardKinematics(pr.m, q, pr.poses);
  return poseError(pr.target, pr.poses.T_B_frame[static_cast<size_t>(pr.frame)]);
}

// Levenberg-Marquardt on the 6-D pose error within the joint box. Joint limits by an
// active set: a joint sitting on a limit whose step points outward is removed from the
// Jacobian and the step re-solved, so the remaining joints make up for it (plain clamping
// of the full step stalls there). Gives up early when the error stalls, so the caller's
// random restart gets the time instead.
bool lma(Problem& pr, Eigen::VectorXd& q, const IkParams& p, Vec6& e) {
  const int n = pr.m.dof();
  double lambda = 1e-2;
  e = errorAt(pr, q);
  double err2 = e.squaredNorm(), err2_window = err2;
  Jac J(6, n), Jf(6, n);
  VecN dq(n);
  Eigen::VectorXd qn(n);
  std::array<bool, 16> fixed{};
  for (int it = 0; it < p.max_iterations; ++it) {
    if (converged(e, p)) return true;
    jacobianInto(pr, J);
    for (int i = 0; i < n; ++i) fixed[static_cast<size_t>(i)] = false;
    for (int pass = 0; pass < 3; ++pass) {
      Jf = J;
      for (int i = 0; i < n; ++i)
        if (fixed[static_cast<size_t>(i)]) Jf.col(i).setZero();
      Eigen::Matrix<double, 6, 6> A = Jf * Jf.transpose();
      A.diagonal().array() += lambda;
      dq = Jf.transpose() * A.ldlt().solve(e);
      bool changed = false;
      for (int i = 0; i < n; ++i) {
        const auto u = static_cast<size_t>(i);
        if (fixed[u]) continue;
        if ((q[i] <= pr.lo[i] && dq[i] < 0) || (q[i] >= pr.hi[i] && dq[i] > 0)) fixed[u] = changed = true;
      }
      if (!changed) break;
    }
    qn = (q + dq).cwiseMax(pr.lo).cwiseMin(pr.hi);
    const Vec6 en = errorAt(pr, qn);
    if (en.squaredNorm() < err2) {
      q = qn;
      e = en;
      err2 = en.squaredNorm();
      lambda = std::max(lambda * 0.2, 1e-9);
    } else {
      lambda *= 10;
      forwardKinematics(pr.m, q, pr.poses);
      if (lambda > 1e5) break;
    }
    if (it % 10 == 9) {
      if (err2 > 0.5 * err2_window) break;  // less than halved in 10 iterations: a local minimum
      err2_window = err2;
    }
  }
  return converged(e, p);
}

struct SqpData {
  Problem* pr;
};

double sqpObjective(unsigned n, const double* x, double* grad, void* data) {
  Problem& pr = *static_cast<SqpData*>(data)->pr;
  const Eigen::Map<const Eigen::VectorXd> q(x, n);
  forwardKinematics(pr.m, q, pr.poses);
  const Vec6 e = poseError(pr.target, pr.poses.T_B_frame[static_cast<size_t>(pr.frame)]);
  if (grad) {
    // d(0.5|e|^2)/dq ~ -J^T e (e decreases along J qdot to first order)
    const Eigen::VectorXd g = -(jacobian(pr.m, pr.poses, pr.frame).transpose() * e);
    for (unsigned i = 0; i < n; ++i) grad[i] = g[i];
  }
  return 0.5 * e.squaredNorm();
}

bool slsqp(Problem& pr, Eigen::VectorXd& q, const IkParams& p, Vec6& e, double seconds_left) {
  const unsigned n = static_cast<unsigned>(q.size());
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_lower_bounds(std::vector<double>(pr.lo.data(), pr.lo.data() + n));
  opt.set_upper_bounds(std::vector<double>(pr.hi.data(), pr.hi.data() + n));
  SqpData d{&pr};
  opt.set_min_objective(sqpObjective, &d);
  opt.set_stopval(0.5 * std::pow(std::min(p.tol_position_m, p.tol_rotation_rad), 2));
  opt.set_xtol_abs(1e-12);
  opt.set_maxeval(p.max_iterations * 2);
  opt.set_maxtime(std::max(seconds_left, 1e-4));
  std::vector<double> x(q.data(), q.data() + n);
  double f = 0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
  }
  q = Eigen::Map<Eigen::VectorXd>(x.data(), n).cwiseMax(pr.lo).cwiseMin(pr.hi);
  forwardKinematics(pr.m, q, pr.poses);
  e = poseError(pr.target, pr.poses.T_B_frame[static_cast<size_t>(pr.frame)]);
  // Polish with a few LMA steps (SLSQP stops near, not at, the tolerance).
  return converged(e, p) || lma(pr, q, p, e);
}
}  // namespace

IkMode parseIkMode(const std::string& s) {
  if (s == "speed") return IkMode::kSpeed;
  if (s == "distance") return IkMode::kDistance;
  if (s == "manipulability") return IkMode::kManipulability;
  throwUsageError("IkParams::mode", "must be speed, distance or manipulability, got '" + s + "'");
}

Vec6 poseError(const Eigen::Isometry3d& target, const Eigen::Isometry3d& current) {
  Vec6 e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd aa(target.linear() * current.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

IkResult solveIk(const RobotModel& m, const Eigen::Isometry3d& target, const Eigen::VectorXd& q_seed,
                 const IkParams& p) {
  m.checkConfiguration(q_seed, "seed");
  if (!(p.time_budget_s > 0)) throwUsageError("IkParams::time_budget_s", "must be > 0");
  const BudgetClock clock(p.cpu_time_budget);
  Problem pr{m, target, p.frame_id < 0 ? m.flangeId() : p.frame_id, {}, m.lower(), m.upper()};
  Rng rng = makeRng(p.seed, 0x1c);
  IkResult best;
  double best_score = -INFINITY;
  const Eigen::VectorXd seed = q_seed.cwiseMax(pr.lo).cwiseMin(pr.hi);
  Eigen::VectorXd q(m.dof());
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0 && clock.elapsed() > p.time_budget_s) break;
    // Attempt 0 from the seed, then random restarts; every fourth is an SLSQP solve (its
    // bound handling escapes minima that LMA's active set does not).
    if (attempt == 0) {
      q = seed;
    } else {
      for (int i = 0; i < m.dof(); ++i) q[i] = uniform(rng, pr.lo[i], pr.hi[i]);
    }
    Vec6 e;
    const bool use_sqp = (attempt % 4) == 3;
    const bool ok = use_sqp ? slsqp(pr, q, p, e, p.time_budget_s - clock.elapsed()) : lma(pr, q, p, e);
    best.attempts = attempt + 1;
    best.sqp_attempts += use_sqp;
    if (!ok) continue;
    double score = 0;
    switch (p.mode) {
      case IkMode::kSpeed:
        score = 0;
        break;
      case IkMode::kDistance:
        score = -(q - q_seed).norm();
        break;
      case IkMode::kManipulability:
        score = manipulability(jacobian(m, q, pr.frame));
        break;
    }
    if (!best.ok || score > best_score) {
      best.ok = true;
      best.q = q;
      best.position_error_m = e.head<3>().norm();
      best.rotation_error_rad = e.tail<3>().norm();
      best.solver = use_sqp ? "slsqp" : "lma";
      best_score = score;
    }
    if (p.mode == IkMode::kSpeed) break;
  }
  best.elapsed_s = clock.wallElapsed();
  return best;
}

}  // namespace probgrasp::robot
