// The closed loop (loop.hpp): sensor frames, policy steps, camera motion, execution.
#include "probgrasp/sim/loop.hpp"

#include <chrono>
#include <cmath>

#include "probgrasp/core/cpu_time.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/look_at.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/sim/blockers.hpp"

namespace probgrasp::sim {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }

// The camera on the view sphere around `centre`: eq 81 (constant linear speed towards the
// goal, projected onto the sphere when the step would cross its radius) and eq 82 as a
// rotation that keeps +z_C on the centre with no turn about z_C (omega_z neglected).
struct Camera {
  Transform T;
  Eigen::Vector3d centre;
  double radius = 0;
  double travelled_m = 0;

  void step(const Eigen::Vector3d& goal, double speed, double dt) {
    const Eigen::Vector3d p = T.translation();
    const Eigen::Vector3d d = goal - p;
    if (d.norm() < 1e-12) return;
    Eigen::Vector3d q = p + std::min(speed * dt, d.norm()) * d.normalized();
    if ((q - centre).norm() < radius) q = centre + radius * (q - centre).normalized();  // proj_S
    const Eigen::Vector3d z_old = T.linear().col(2);
    const Eigen::Vector3d z_new = (centre - q).normalized();
    T.linear() = Eigen::Quaterniond::FromTwoVectors(z_old, z_new).toRotationMatrix() * T.linear();
    travelled_m += (q - p).norm();
    T.translation() = q;
  }
  // With the arm: the camera is where its forward kinematics puts it.
  void follow(const Transform& T_new) {
    travelled_m += (T_new.translation() - T.translation()).norm();
    T = T_new;
  }
};

void addMs(std::map<std::string, double>& m, const std::string& k, double v) { m[k] += v; }

// The start configuration's validity: the map's margins with the table top as the plane.
robot::CollisionMapParams armValidity(const SimScene& scene) {
  robot::CollisionMapParams p;
  p.table_height_m = scene.params.table_top_z_m;
  return p;
}

}  // namespace

Intrinsics LoopParams::intrinsics() const {
  Intrinsics k;
  k.width = width_px;
  k.height = height_px;
  k.fx = k.fy = focal_vga_px * width_px / 640.0;
  k.cx = (width_px - 1) / 2.0;
  k.cy = (height_px - 1) / 2.0;
  k.depth_unit_m = depth_unit_m;
  return k;
}

void LoopParams::validate(const std::string& source) const {
  const bool vga = width_px == 640 && height_px == 480, qvga = width_px == 320 && height_px == 240;
  if (!vga && !qvga) throwUsageError("resolution", source + ": expected 640x480 or 320x240");
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throwUsageError(name, source + ": must be a positive number");
  };
  positive(sensor_rate_hz, "sensor_rate_hz");
  positive(policy_rate_hz, "policy_rate_hz");
  positive(control_rate_hz, "control_rate_hz");
  positive(linear_speed_m_s, "linear_speed_m_s");
  positive(workspace_size_m, "workspace_size_m");
  positive(focal_vga_px, "focal_vga_px");
  if (!(table_clearance_m >= 0)) throwUsageError("table_clearance_m", source + ": must be >= 0");
  for (const double d : standoffs_m)
    if (!std::isfinite(d) || std::abs(d) > 0.05)
      throwUsageError("standoffs_m", source + ": every depth must be in [-0.05, 0.05] m");
  if (policy_rate_hz > sensor_rate_hz) throwUsageError("policy_rate_hz", source + ": must not exceed sensor_rate_hz");
  if (view_candidates < 3) throwUsageError("view_candidates", source + ": must be >= 3");
  if (max_views < 1) throwUsageError("max_views", source + ": must be >= 1");
  if (!(p_threshold >= 0 && p_threshold <= 1)) throwUsageError("p_threshold", source + ": must be in [0, 1]");
  for (const double t : nbv_theta_deg)
    if (!(t >= 0 && t <= 90)) throwUsageError("nbv_theta_deg", source + ": every angle must be in [0, 90] deg");
}

double GraspContext::openingFor(double width_m) const {
  return params.poses.open_to_max ? gripper->max_opening_m
                                  : std::min(gripper->max_opening_m, width_m + 2 * params.poses.opening_margin_m);
}

Eigen::AlignedBox3d trialWorkspace(const SimScene& scene, const LoopParams& lp) {
  const Eigen::AlignedBox3d b = scene.targetObject().worldBounds();
  const double h = lp.workspace_size_m / 2;
  const double z0 = scene.params.table_top_z_m - lp.workspace_below_table_m;
  return Eigen::AlignedBox3d(Eigen::Vector3d(b.center().x() - h, b.center().y() - h, z0),
                             Eigen::Vector3d(b.center().x() + h, b.center().y() + h, z0 + lp.workspace_size_m));
}

nlohmann::json toJson(const TrialResult& r, bool wall_times) {
  nlohmann::json j;
  j["outcome"] = r.outcome;
  j["st_sim_s"] = r.st_sim_s;
  j["distance_m"] = r.distance_m;
  j["views"] = r.views;
  j["frames_fused"] = r.frames_fused;
  j["final_p_fc"] = r.final_p_fc;
  j["last_plan"] = r.last_plan;
  j["grasp"] = r.grasp ? grasp::toJson(*r.grasp) : nlohmann::json(nullptr);
  j["opening_m"] = r.opening_m;
  j["execution"] = r.execution ? toJson(*r.execution) : nlohmann::json(nullptr);
  if (!r.arm.is_null()) j["arm"] = r.arm;
  j["analytic"] = r.analytic ? toJson(*r.analytic) : nlohmann::json(nullptr);
  j["analytic_agrees"] =
      (r.execution && r.analytic) ? nlohmann::json(r.execution->success == r.analytic->ok()) : nlohmann::json(nullptr);
  if (wall_times) {
    nlohmann::json w;
    w["st_wall_s"] = r.st_wall_s;
    w["sim_s_per_wall_s"] = r.st_wall_s > 0 ? r.st_sim_s / r.st_wall_s : 0.0;
    w["st_cpu_s"] = r.st_cpu_s;
    w["sim_s_per_cpu_s"] = r.st_cpu_s > 0 ? r.st_sim_s / r.st_cpu_s : 0.0;
    w["execution_wall_s"] = r.execution_wall_s;
    w["stage_total_ms"] = r.stage_total_ms;
    w["policy_step_ms"] = r.policy_step_ms;
    w["policy_step_cpu_ms"] = r.policy_step_cpu_ms;
    j["wall"] = w;
  }
  return j;
}

TrialResult runTrial(const SimScene& scene, const Policy& policy, const TrialInputs& in, std::uint64_t seed,
                     bool record) {
  const LoopParams& lp = in.loop;
  lp.validate("loop");
  in.physics.validate("physics");
  if (!in.noise_model || !in.grasp.gripper || !in.grasp.lut)
    throwUsageError("inputs", "noise model, gripper and LUT are required");
  const auto wall0 = Clock::now();
  const double cpu0 = processCpuSeconds();
  TrialResult r;

  fusion::FusionParams fp = in.fusion;
  fp.bounds = trialWorkspace(scene, lp);
  std::unique_ptr<fusion::Integrator> integrator = fusion::makeIntegrator(fp, *in.noise_model);

  geometry::Renderer renderer;
  const TriangleMesh table = scene.tableMesh();
  renderer.add({&table, Transform::Identity(), -1, 0});
  for (const SimObject& o : scene.objects) renderer.add({o.mesh.get(), o.T_W_O, o.id, 1});
  renderer.build();
  const Intrinsics k = lp.intrinsics();

  Eigen::AlignedBox3d box = scene.targetObject().worldBounds();
  box.min().array() -= lp.bbox_margin_m;
  box.max().array() += lp.bbox_margin_m;
  // The planner refuses a box beyond the volume; a target taller than the cube (its top
  // above table + 0.27 m) is evaluated inside the cube, as the thesis's fixed workspace does.
  box = box.intersection(*fp.bounds);  // set above (trialWorkspace)
  Camera cam;
  cam.centre = scene.targetObject().worldBounds().center();
  cam.T = lookAt(scene.T_W_camera_start.translation(), cam.centre);
  // With the arm: its start configuration (the view moved when unreachable), its camera.
  const double control_dt = 1.0 / lp.control_rate_hz;
  std::optional<ArmMotion> arm;
  nlohmann::json arm_start;
  double arm_start_s = 0, arm_start_cpu_s = 0;  // the start search: setup (the arm waits), not search time
  if (in.arm_robot) {
    const auto a = Clock::now();
    const double c = processCpuSeconds();
    in.arm.validate("arm");
    const std::optional<ArmStart> s0 = armStart(*in.arm_robot, cam.T, cam.centre, armValidity(scene), in.arm, seed);
    if (!s0) {
      r.outcome = "abort";
      r.arm = {{"failure", "start_unreachable"}};
      return r;
    }
    arm.emplace(*in.arm_robot, in.arm_map, in.arm.controller(control_dt, lp.linear_speed_m_s), s0->q);
    cam.T = arm->cameraPose();
    arm_start = {{"retreat_m", s0->retreat_m}, {"tilt_deg", s0->tilt_deg}};
    arm_start_s = std::chrono::duration<double>(Clock::now() - a).count();
    arm_start_cpu_s = processCpuSeconds() - c;
    addMs(r.stage_total_ms, "arm_start", 1e3 * arm_start_s);
  }
  cam.radius = (cam.T.translation() - cam.centre).norm();
  const Eigen::Vector3d rel = cam.T.translation() - cam.centre;
  const double phi0 = std::atan2(rel.y(), rel.x());
  const double theta0 = std::acos(std::clamp(rel.z() / cam.radius, -1.0, 1.0));
  auto candidate = [&](int i) {
    const double phi = phi0 + 2 * M_PI * i / lp.view_candidates;
    return Eigen::Vector3d(cam.centre + cam.radius * Eigen::Vector3d(std::sin(theta0) * std::cos(phi),
                                                                     std::sin(theta0) * std::sin(phi),
                                                                     std::cos(theta0)));
  };
  int goal_index = 1;
  Eigen::Vector3d goal = policy.motion == Motion::NextBestView ? cam.T.translation() : candidate(goal_index);
  std::optional<explore::ViewPlanner> nbv;
  if (policy.motion == Motion::NextBestView) {
    explore::PlannerParams np = in.nbv;
    if (!lp.nbv_theta_deg.empty()) np.candidates.theta_deg = lp.nbv_theta_deg;
    nbv.emplace(explore::GridGeometry::of(integrator->volume()), scene.targetObject().worldBounds(), k, np);
  }

  grasp::GraspParams gp = in.grasp.params;
  gp.evaluator = policy.evaluator;
  gp.pairs.p_threshold = lp.p_threshold;
  gp.poses.open_to_max = lp.open_to_max;
  gp.poses.outside_is_occupied = lp.outside_is_occupied;
  if (lp.table_plane) {
    gp.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), scene.params.table_top_z_m};
    gp.execution.plane_clearance_m = lp.table_clearance_m;
  }
  if (!lp.standoffs_m.empty()) gp.execution.standoffs_m = lp.standoffs_m;
  gp.execution.check_approach = lp.approach_check;

  sensor::DepthNoiseParams noise = in.noise;
  if (!lp.sensor_noise) {
    noise.gaussian = false;
    noise.material_noise = false;
    noise.edges.enabled = false;
    noise.max_sigma_m = 0;
  }
  RenderedView view;
  const double frame_dt = 1.0 / lp.sensor_rate_hz;
  double clock = 0;  // camera time [s]
  int frame = 0;
  auto advance = [&](double until) {
    const auto a = Clock::now();
    while (clock + 1e-12 < until) {
      const double dt = std::min(control_dt, until - clock);
      if (policy.motion != Motion::InitialView && arm) {
        arm->step(goal, cam.centre, cam.radius, dt);
        cam.follow(arm->cameraPose());
      } else if (policy.motion != Motion::InitialView) {
        cam.step(goal, lp.linear_speed_m_s, dt);
      }
      clock += dt;
    }
    addMs(r.stage_total_ms, "control", msSince(a));
  };
  for (int step = 0;; ++step) {
    const auto step0 = Clock::now();
    const double step_cpu0 = processCpuSeconds();
    const double tick = (step + 1) / lp.policy_rate_hz;
    // Sensor frames of this policy period, fused as they arrive.
    while (frame * frame_dt < tick - 1e-9) {
      advance(frame * frame_dt);
      auto a = Clock::now();
      renderer.renderInto(k, cam.T, view, lp.max_render_depth_m);
      addMs(r.stage_total_ms, "render", msSince(a));
      a = Clock::now();
      DepthFrame f;
      f.index = frame;
      f.timestamp_s = frame * frame_dt;
      f.T_W_C = cam.T;
      r.camera_path.push_back(cam.T);
      f.depth = sensor::applyDepthNoise(view, k, *in.noise_model, noise, seed, static_cast<std::uint64_t>(frame));
      f.source = "sim frame " + std::to_string(frame);
      addMs(r.stage_total_ms, "noise", msSince(a));
      a = Clock::now();
      integrator->integrate(f, k);
      addMs(r.stage_total_ms, "integrate", msSince(a));
      if (record) r.frames.push_back(std::move(f));
      ++frame;
      ++r.frames_fused;
    }
    advance(tick);
    r.policy_poses.push_back(cam.T);
    // Policy step: evaluate grasps.
    auto a = Clock::now();
    const grasp::GraspResult g = grasp::planGrasps(integrator->volume(), integrator->params(), box, *in.grasp.gripper,
                                                   *in.grasp.lut, gp, in.grasp.reach);
    addMs(r.stage_total_ms, "plan", msSince(a));
    ++r.views;
    r.final_p_fc = g.best_p_fc;
    r.last_plan = {{"pairs", g.pairs},
                   {"pairs_resolved", g.pairs_resolved},
                   {"collision_free", g.collision_free},
                   {"removed", g.removed},
                   {"first_removal", g.first_removal}};
    const bool available = !g.grasps.empty() && g.grasps.front().feasible;
    r.policy_step_ms.push_back(msSince(step0));
    r.policy_step_cpu_ms.push_back(1e3 * (processCpuSeconds() - step_cpu0));
    const bool may_stop = r.views >= policy.forced_views;
    if (available && may_stop) {
      r.grasp = g.grasps.front();
      break;
    }
    if (policy.motion == Motion::InitialView || r.views >= lp.max_views) {
      if (lp.explain_abort && g.pairs > 0) {
        GraspContext ctx = in.grasp;
        ctx.params.poses.open_to_max = lp.open_to_max;
        r.last_plan["blockers"] = explainBlockers(
            integrator->volume(), integrator->params(), box, *in.grasp.gripper, *in.grasp.lut, gp, g.pose_min_weight,
            ctx.openingFor(in.grasp.gripper->max_opening_m), scene.params.table_top_z_m);
      }
      break;
    }
    if (nbv) {
      // Next best view (eq 70), re-planned every policy step; the camera heads for it on
      // the candidates' sphere.
      a = Clock::now();
      const explore::NbvResult v = nbv->plan(integrator->volume(), integrator->params(), cam.T, policy.gain);
      addMs(r.stage_total_ms, "nbv", msSince(a));
      if (const explore::CandidateResult* c = v.chosenCandidate()) {
        goal = c->view.T_W_C.translation();
        cam.radius = (goal - cam.centre).norm();
      }
      r.policy_step_ms.back() = msSince(step0);
      r.policy_step_cpu_ms.back() = 1e3 * (processCpuSeconds() - step_cpu0);
    } else if ((cam.T.translation() - goal).norm() < (arm ? in.arm.goal_tolerance_m : 1e-3)) {
      // The circular scan's next candidate once the current one is reached.
      goal = candidate(++goal_index);
    }
  }
  r.st_sim_s = clock;
  r.distance_m = cam.travelled_m;
  r.st_wall_s = std::chrono::duration<double>(Clock::now() - wall0).count() - arm_start_s;
  r.st_cpu_s = processCpuSeconds() - cpu0 - arm_start_cpu_s;
  if (arm) {
    r.arm = toJson(*arm);
    r.arm["start_moved"] = arm_start;
  }
  if (!r.grasp) {
    r.outcome = "abort";
    return r;
  }
  if (arm) {
    // The path from the stop configuration to the pre-grasp (none: "no-path").
    const auto a = Clock::now();
    const std::unique_ptr<ArmSceneChecker> checker = sceneChecker(*in.arm_robot, scene, in.arm.path);
    const JointPath path = planPreGraspPath(*in.arm_robot, *checker, *in.grasp.gripper, r.grasp->T_W_tcp,
                                            in.physics.pre_grasp_distance_m, arm->q(), in.arm.path, seed);
    addMs(r.stage_total_ms, "path", msSince(a));
    r.arm["path"] = toJson(path);
    if (!path.found) {
      r.outcome = "no-path";
      return r;
    }
  }
  const auto e0 = Clock::now();
  GraspContext ctx = in.grasp;
  ctx.params.poses.open_to_max = lp.open_to_max;
  r.opening_m = ctx.openingFor(r.grasp->width_m);
  r.execution = executeGrasp(scene, *in.grasp.gripper, r.grasp->T_W_tcp, r.opening_m, in.physics);
  r.analytic =
      analyticGraspCheck(scene, *in.grasp.gripper, r.grasp->T_W_tcp, r.opening_m, in.physics.fingerContactFriction());
  r.execution_wall_s = std::chrono::duration<double>(Clock::now() - e0).count();
  r.outcome = r.execution->success ? "success" : "failure";
  return r;
}

}  // namespace probgrasp::sim
