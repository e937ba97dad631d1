// The joint-space path to the pre-grasp (path_planner.hpp): straight line, else OMPL's
// RRT-Connect with a seeded sampler and a counted (deterministic) budget.
#include "probgrasp/sim/path_planner.hpp"

#include <chrono>
#include <cmath>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/ik.hpp"

namespace probgrasp::sim {
namespace ob = ompl::base;
namespace og = ompl::geometric;

void PathParams::validate(const std::string& source) const {
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throwUsageError(name, source + ": must be a positive number");
  };
  positive(time_budget_s, "path_time_budget_s");
  positive(check_step_rad, "path_check_step_rad");
  positive(goal_ik_budget_s, "path_goal_ik_budget_s");
  if (max_iterations < 1) throwUsageError("path_max_iterations", source + ": must be >= 1");
  if (goal_ik_attempts < 1) throwUsageError("path_goal_ik_attempts", source + ": must be >= 1");
  if (!(clearance_m >= 0)) throwUsageError("path_clearance_m", source + ": must be >= 0");
  if (!(limit_margin_rad >= 0)) throwUsageError("path_limit_margin_rad", source + ": must be >= 0");
  if (!(range_rad >= 0)) throwUsageError("path_range_rad", source + ": must be >= 0");
}

bool motionValid(const ValidityFn& valid, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step_rad) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / step_rad)));
  for (int i = 0; i <= n; ++i)
    if (!valid(a + (b - a) * (static_cast<double>(i) / n))) return false;
  return true;
}

nlohmann::json toJson(const JointPath& p) {
  return {{"found", p.found},
          {"method", p.method},
          {"failure", p.failure},
          {"waypoints", p.waypoints.size()},
          {"length_rad", p.length_rad},
          {"iterations", p.iterations},
          {"validity_checks", p.validity_checks}};
}

namespace {

// OMPL's uniform sampler with its own generator seeded from the trial (OMPL's default
// seeds every generator from one process-wide sequence, so a run's samples would depend
// on what ran before it).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

double pathLength(const std::vector<Eigen::VectorXd>& w) {
  double L = 0;
  for (size_t i = 1; i < w.size(); ++i) L += (w[i] - w[i - 1]).norm();
  return L;
}

}  // namespace

JointPath planJointPath(const robot::RobotModel& m, const ValidityFn& valid, const Eigen::VectorXd& start,
                        const Eigen::VectorXd& goal, const PathParams& p, std::uint64_t seed) {
  p.validate("arm");
  m.checkConfiguration(start, "start");
  m.checkConfiguration(goal, "goal");
  JointPath r;
  long checks = 0;
  const ValidityFn counted = [&](const Eigen::VectorXd& q) {
    ++checks;
    return valid(q);
  };
  if (!counted(start)) {
    r.failure = "start_invalid";
  } else if (!counted(goal)) {
    r.failure = "goal_invalid";
  } else if (motionValid(counted, start, goal, p.check_step_rad)) {
    r.found = true;
    r.method = "straight";
    r.waypoints = {start, goal};
  } else {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const int n = m.dof();
    auto space = std::make_shared<ob::RealVectorStateSpace>(n);
    ob::RealVectorBounds bounds(n);
    for (int j = 0; j < n; ++j) {
      bounds.setLow(j, m.joints[static_cast<size_t>(j)].lower_rad);
      bounds.setHigh(j, m.joints[static_cast<size_t>(j)].upper_rad);
    }
    space->setBounds(bounds);
    const auto sampler_seed = static_cast<std::uint32_t>(seed % 0xfffffffbULL) + 1u;  // OMPL refuses seed 0
    space->setStateSamplerAllocator(
        [sampler_seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, sampler_seed); });
    og::SimpleSetup ss(space);
    auto toEigen = [n](const ob::State* s) {
      const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
      Eigen::VectorXd q(n);
      for (int j = 0; j < n; ++j) q[j] = v->values[j];
      return q;
    };
    ss.setStateValidityChecker([&](const ob::State* s) { return counted(toEigen(s)); });
    // OMPL checks a motion at segments of this fraction of the space's extent (L2, which is
    // at least the max norm: at least as fine as check_step_rad).
    ss.getSpaceInformation()->setStateValidityCheckingResolution(p.check_step_rad / space->getMaximumExtent());
    ob::ScopedState<> s0(space), s1(space);
    for (int j = 0; j < n; ++j) {
      s0[static_cast<unsigned>(j)] = start[j];
      s1[static_cast<unsigned>(j)] = goal[j];
    }
    ss.setStartAndGoalStates(s0, s1);
    auto planner = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
    if (p.range_rad > 0) planner->setRange(p.range_rad);
    ss.setPlanner(planner);
    ss.setup();
    int evaluations = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerTerminationCondition ptc([&] {
      ++evaluations;
      return evaluations > p.max_iterations ||
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > p.time_budget_s;
    });
    const ob::PlannerStatus status = ss.getPlanner()->solve(ptc);
    r.iterations = evaluations;
    if (status == ob::PlannerStatus::EXACT_SOLUTION) {
      const og::PathGeometric& path = *ss.getProblemDefinition()->getSolutionPath()->as<og::PathGeometric>();
      for (std::size_t i = 0; i < path.getStateCount(); ++i) r.waypoints.push_back(toEigen(path.getState(i)));
      r.found = true;
      r.method = "rrt_connect";
    } else {
      r.failure = "budget";
    }
  }
  r.length_rad = pathLength(r.waypoints);
  r.validity_checks = checks;
  return r;
}

JointPath planPreGraspPath(const robot::RobotModel& m, const ArmSceneChecker& checker,
                           const grasp::GripperModel& gripper, const Transform& T_W_tcp, double pre_grasp_distance_m,
                           const Eigen::VectorXd& q_stop, const PathParams& p, std::uint64_t seed) {
  p.validate("arm");
  Transform T_pre = T_W_tcp;
  T_pre.pretranslate(-pre_grasp_distance_m * T_W_tcp.linear().col(2));  // as execution.cpp's handAt
  const Transform T_W_flange = T_pre * gripper.T_flange_tcp.inverse();
  robot::IkParams ik;
  ik.time_budget_s = p.goal_ik_budget_s;
  ik.cpu_time_budget = true;
  const ValidityFn valid = [&](const Eigen::VectorXd& q) { return checker.valid(q); };
  for (int k = 0; k < p.goal_ik_attempts; ++k) {
    ik.seed = seed + static_cast<std::uint64_t>(k);
    const robot::IkResult sol = robot::solveIk(m, T_W_flange, k == 0 ? q_stop : m.ready, ik);
    if (sol.ok && valid(sol.q)) return planJointPath(m, valid, q_stop, sol.q, p, seed);
  }
  JointPath r;
  r.failure = "goal_ik";
  return r;
}

}  // namespace probgrasp::sim
