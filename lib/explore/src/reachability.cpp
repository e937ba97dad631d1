#include "reachability.hpp"

#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/validity.hpp"

namespace probgrasp::explore {

robot::IkParams RobotState::defaultIkParams() {
  robot::IkParams p;
  p.mode = robot::IkMode::kSpeed;
  p.time_budget_s = 0.005;
  p.cpu_time_budget = true;  // load on the machine must not change which candidates are reachable
  return p;
}

namespace detail {
namespace {

std::string reasonText(unsigned r) {
  std::string s;
  auto add = [&](const char* t) { s += (s.empty() ? "" : ", ") + std::string(t); };
  if (r & robot::kNearJointLimit) add("near a joint limit");
  if (r & robot::kLowManipulability) add("low manipulability");
  if (r & robot::kSelfCollision) add("self-collision");
  if (r & robot::kTableContact) add("table contact");
  return "invalid: " + s;
}

Transform cameraOnFlange(const RobotState& robot) {
  if (robot.T_E_C) return *robot.T_E_C;
  for (const robot::NamedFrame& f : robot.model->frames)
    if (f.name == "camera") return f.T_flange_frame;
  throwUsageError("T_E_C", "robot " + robot.model->name + " has no frame 'camera': give the hand-eye transform");
}

}  // namespace

Reach checkReachability(const RobotState& robot, const Transform& T_W_C, int candidate_index) {
  const robot::RobotModel& m = *robot.model;
  const Transform T_B_E = robot.T_W_B.inverse() * T_W_C * cameraOnFlange(robot).inverse();
  robot::IkParams ik = robot.ik;
  ik.frame_id = -1;
  ik.seed = robot.ik.seed + static_cast<std::uint64_t>(candidate_index);
  const Eigen::VectorXd seed = robot.q.size() ? robot.q : m.ready;
  m.checkConfiguration(seed, "q");
  const robot::IkResult r = robot::solveIk(m, T_B_E, seed, ik);
  Reach out;
  if (!r.ok) {
    out.note = "no IK solution";
    return out;
  }
  const unsigned why = robot::solutionInvalidityReasons(m, robot.validity, r.q);  // the exact check of the full q
  if (why) {
    out.note = reasonText(why);
    return out;
  }
  out.reachable = true;
  out.q = r.q;
  return out;
}

}  // namespace detail
}  // namespace probgrasp::explore
