#pragma once
// The closed loop of thesis 5.4 (Fig 14) on a simulated scene: the flange camera renders
// depth frames at the sensor rate (Embree, D435 noise of Ahn et al. 2019 per frame) that
// are fused as they arrive; at the policy rate the grasp planner evaluates the volume
// (bbox of the target from the simulator); the loop stops when the best feasible grasp
// passes P_thr (or, for the forced policies, not before N views), otherwise the camera
// moves on towards the next view on the view sphere at the linear speed of Table 9 with
// look-at (eq 81-82); after `max_views` policy steps it aborts. A stop executes the grasp
// in Bullet (execution.hpp) and checks it analytically.
//
// With a robot (TrialInputs::arm_robot) the camera is the arm's: its joints are integrated
// at the control rate under lib/control's controller (arm_motion.hpp: eq 81-83 towards the
// chosen view with look-at, eq 89's repulsion from the collision map, joint position,
// velocity and acceleration limits), and a stop plans the joint-space path from the stop
// configuration to the pre-grasp (path_planner.hpp: straight line or RRT-Connect against
// the scene's ground truth); none within the budget gives the outcome "no-path".
// Without a robot the camera moves kinematically towards the chosen view at the control
// rate (eq 81 with proj_S, eq 82 as an instantaneous look-at that neglects omega_z) and
// "no-path" never occurs. The next-best-view planner runs without a robot either way
// (every view reachable).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/explore/next_best_view.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/sensor/depth_noise.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/sim/arm_motion.hpp"
#include "probgrasp/sim/execution.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim {

/// How the camera moves between policy steps.
enum class Motion {
  InitialView,   ///< stays at the start view; one evaluation, then grasp or abort
  Circular,      ///< the fixed scan: view candidates on a circle around the target (thesis 2.2)
  NextBestView,  ///< lib/explore's ViewPlanner each policy step (thesis 4.3, eq 66-71)
};

struct Policy {
  std::string name;  ///< as given: initial-view | circular | forced-N | antipodal-energy | cluster
  Motion motion = Motion::Circular;
  int forced_views = 0;  ///< no stop before this many views (forced-N)
  grasp::Evaluator evaluator = grasp::Evaluator::Probabilistic;
  explore::GainKind gain = explore::GainKind::AverageEntropy;  ///< NextBestView only
};
/// initial-view | circular | forced-N | ours (average entropy, eq 67) | ours-se (summed
/// entropy) | ours-rs (rear side) | ours-unknown (unknown-voxel count) | antipodal-energy |
/// cluster (ours' exploration with that chapter-2 evaluator); UsageError naming `field`.
Policy parsePolicy(const std::string& name, const std::string& field = "policy");

/// Loop parameters (configs/sim/*.yaml section `loop`); units in the names.
struct LoopParams {
  int width_px = 320, height_px = 240;  ///< sensor resolution (640x480 or 320x240)
  double focal_vga_px = 615.0;          ///< fx = fy at 640x480, scaled with the width
  double depth_unit_m = 1e-4;
  double max_render_depth_m = 3.0;
  double sensor_rate_hz = 30.0;           ///< frames fused as they arrive
  double policy_rate_hz = 5.0;            ///< Table 9
  double control_rate_hz = 1000.0;        ///< camera motion integration
  double linear_speed_m_s = 0.05;         ///< Table 9: 5 cm/s
  int view_candidates = 16;               ///< Table 9 |T_c|: the circular scan's stops
  int max_views = 100;                    ///< Table 9: then abort
  double p_threshold = 0.85;              ///< Table 9 P_thr
  double workspace_size_m = 0.3;          ///< Table 9: TSDF cube edge
  double workspace_below_table_m = 0.03;  ///< cube starts this far below the table top
  double bbox_margin_m = 0.01;            ///< the simulator's target bbox, grown by this
  /// false = exact depth (no Gaussian, material or edge noise; still quantised): the
  /// noise-free control run beside the D435 one.
  bool sensor_noise = true;
  /// Polar angles of the next-best-view candidates [deg] (non-empty: replaces
  /// explore::CandidateParams::theta_deg, whose default {15, 30} are the thesis's).
  std::vector<double> nbv_theta_deg;
  /// The pre-grasp opening: the gripper's maximum (true, grasp::PoseParams' default) or
  /// the grasp width + 2 x opening margin (false): less of the hand sweeps unknown space.
  bool open_to_max = true;
  /// On an abort with pairs above P_thr: the census of the gripper points that block the
  /// best pairs' poses (blockers.hpp) in the trial line's `last_plan.blockers`.
  bool explain_abort = false;
  /// The planner's reading of the gripper points outside the fusion cube
  /// (grasp::PoseParams::outside_is_occupied): true is eq 108 with the outside as unknown.
  bool outside_is_occupied = true;
  /// The table top as the planner's support plane (grasp::ExecutionParams::
  /// support_plane at z = table top): the hand must stay `table_clearance_m` above it.
  bool table_plane = false;
  double table_clearance_m = 0.0;
  /// Finger depths along the approach [m] (grasp::ExecutionParams::standoffs_m; empty: the
  /// planner's default {0}).
  std::vector<double> standoffs_m;
  /// The planner's approach sweep (grasp::ExecutionParams::check_approach): false leaves
  /// the hand's path from the pre-grasp to Bullet, as the thesis's loop (eq 108 at the
  /// grasp pose only) does.
  bool approach_check = true;
  Intrinsics intrinsics() const;
  void validate(const std::string& source) const;
};

/// Everything the planner needs besides the volume (the CLI's GraspSetup).
struct GraspContext {
  const grasp::GripperModel* gripper = nullptr;
  const stats::FcLut* lut = nullptr;
  grasp::GraspParams params;
  const grasp::Reachability* reach = nullptr;
  /// The pre-grasp opening for a grasp of this width.
  double openingFor(double width_m) const;
};

struct TrialInputs {
  LoopParams loop;
  fusion::FusionParams fusion;  ///< bounds are set per trial (the workspace cube)
  const sensor::NoiseModel* noise_model = nullptr;
  sensor::DepthNoiseParams noise;  ///< applied to every frame
  GraspContext grasp;
  PhysicsParams physics;
  explore::PlannerParams nbv;  ///< the next-best-view policies' planner
  /// The simulated arm (null: the kinematic camera); its collision map may be null (no
  /// repulsion).
  const robot::RobotModel* arm_robot = nullptr;
  const robot::CollisionMap* arm_map = nullptr;
  ArmParams arm;
};

/// One trial's result; `toJson(r, false)` has only deterministic fields.
struct TrialResult {
  std::string outcome;  ///< success | failure | abort | no-path
  double st_sim_s = 0;  ///< search time, simulated: bbox received -> grasp chosen
  double st_wall_s = 0;
  double st_cpu_s = 0;    ///< the process's CPU time over the same span (one core with --threads 1)
  double distance_m = 0;  ///< camera (end-effector) path length before the stop
  int views = 0;          ///< policy steps taken
  int frames_fused = 0;
  double final_p_fc = 0;  ///< best P_fc at the last evaluation
  /// The last evaluation's counts: pairs passing, resolved, collision-free, removed per
  /// reason and the best candidate's first removal (why no grasp was feasible).
  nlohmann::json last_plan;
  std::optional<grasp::Grasp> grasp;
  double opening_m = 0;
  std::optional<ExecutionResult> execution;
  std::optional<AnalyticCheck> analytic;
  /// Wall-clock per stage [ms]: totals of render, noise, integrate, control (camera or arm
  /// motion), plan, nbv, and with the arm arm_start and path; the policy steps (frames,
  /// motion, evaluation, next view) as samples.
  std::map<std::string, double> stage_total_ms;
  std::vector<double> policy_step_ms;
  std::vector<double> policy_step_cpu_ms;  ///< the same steps in process CPU time
  double execution_wall_s = 0;
  /// With the arm: start configuration, limit counters, the path to the pre-grasp.
  nlohmann::json arm;
  std::vector<DepthFrame> frames;  ///< every fused frame when recording
  /// T_W_C of every sensor frame and at every policy step's evaluation (Fig 36's path and
  /// frusta, trial_figure.hpp); not in the JSON line.
  std::vector<Transform> camera_path, policy_poses;
};

nlohmann::json toJson(const TrialResult& r, bool wall_times);

/// Runs the loop on `scene`. Deterministic for a given (scene, policy, inputs, seed):
/// the noise of frame n uses stream n of `seed`. `record` keeps the fused frames.
TrialResult runTrial(const SimScene& scene, const Policy& policy, const TrialInputs& in, std::uint64_t seed,
                     bool record = false);

/// The fusion workspace of a trial: a cube of `workspace_size_m` centred (x, y) on the
/// target's bbox centre, from the table top minus `workspace_below_table_m` upwards.
Eigen::AlignedBox3d trialWorkspace(const SimScene& scene, const LoopParams& lp);

}  // namespace probgrasp::sim
