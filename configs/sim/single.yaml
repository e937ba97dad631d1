# `probgrasp sim --setup single` (thesis 5.4, Table 9; THESIS-NOTES note 18). Units in the
# key names. The `fusion` section overrides configs/fusion/simulation.yaml (Table 9's
# 0.3 m cube of 80 voxels per side).
loop:
  resolution: 320x240          # 640x480 (the D435 mode) or 320x240 (half, for speed)
  focal_vga_px: 615.0          # fx = fy at 640x480, scaled with the width
  sensor_rate_hz: 30.0         # frames fused as they arrive
  policy_rate_hz: 5.0          # Table 9
  control_rate_hz: 1000.0      # camera motion integration
  linear_speed_m_s: 0.05       # Table 9: 5 cm/s
  view_candidates: 16          # Table 9 |T_c| (the circular scan's stops)
  max_views: 100               # Table 9: then abort
  p_threshold: 0.85            # Table 9 P_thr
  workspace_size_m: 0.3        # Table 9: TSDF cube edge
  workspace_below_table_m: 0.03
  bbox_margin_m: 0.01          # the simulator's target bbox grown by this
  sensor_noise: true           # false: exact depth (the noise-free control)
  nbv_theta_deg: [45, 70]      # NBV candidates' polar angles [deg]; unset: explore's [15, 30],
                               # from which the side walls (the contacts) are seen at 60-75 deg
                               # incidence and no pair passes P_thr (bench/sim/RESULTS.md)
  explain_abort: true          # an abort with pairs above P_thr: last_plan.blockers (eq 108 census)
  outside_is_occupied: false   # gripper points outside the 0.3 m cube read free (the cube cannot hold
                               # the 0.21 m palm around a long object; the table is the plane below)
  table_plane: true            # the table top as the planner's support plane
  table_clearance_m: 0.0
  open_to_max: true            # pre-grasp opening: max (true) or width + 2 cm (false)
  approach_check: false        # lib/grasp's approach sweep off: eq 108 at the grasp pose only, as the
                               # thesis's loop; Bullet judges the approach. The sweep reads the TSDF's
                               # band behind the target's own rim as occupied (chips can, exact depth,
                               # seeds 1-2: 0/4 stops with it, 4/4 held without; bench/sim/RESULTS.md)
physics:
  object_friction: 0.2         # thesis 5.4
  finger_friction: 0.5         # thesis 5.4; used by friction_combine: product (0.2 x 0.5 = 0.1)
  friction_combine: pair       # pair: a finger contact's coefficient is finger_pair_friction;
                               # product: Bullet's/PyBullet's default (lib/sim README "Friction")
  finger_pair_friction: 0.4663 # tan(25 deg): Table 9's critical ramp angle, the planner's cone
  table_friction: 0.5
  grip_force_n: 10.0           # Table 9
  pre_grasp_distance_m: 0.10
  lift_m: 0.10                 # thesis: success = lifted by 10 cm
  hold_s: 1.0
  time_step_s: 0.0005          # Bullet step; PyBullet's 1/240 s lets held objects creep out
scene:
  table_top_z_m: 0.0
  region_centre_xy_m: [0.5, 0.0]
  single_half_extent_m: [0.05, 0.10]
start_view:
  theta_deg: 50.0              # polar angle from the vertical
  phi_deg: 180.0               # azimuth: from the robot's side
  distance_m: 0.45
  theta_jitter_deg: 5.0
  phi_jitter_deg: 10.0
  distance_jitter_m: 0.03
arm:                           # the simulated Panda (used with `probgrasp sim --robot panda`)
  alpha: 0.1                   # repulsive weight (eq 89)
  beta: 10.0                   # null-space weight (eq 89)
  d_thr_rad: 0.3               # activation threshold of eq 88
  knn_k: 500                   # collision-map neighbours per query (eq 87)
  goal_tolerance_m: 0.005      # a view counts as reached within this distance
  start_rolls: 8               # rolls about the optical axis tried for the start IK
  start_ik_budget_s: 0.01      # per roll, thread CPU time
  start_max_retreat_m: 0.2     # an unreachable start view moves out along its ray by up to this (5 cm steps)
  start_max_tilt_deg: 20.0     # ... and tilts on the view sphere by up to this (10 deg steps)
  collision_map_step_deg: 7.5  # the cached joint-space collision map (thesis 4.5.1)
  path_time_budget_s: 2.0      # thesis 5.4: 2 s for the path to the pre-grasp
  path_max_iterations: 20000   # RRT-Connect iterations (the deterministic budget)
  path_check_step_rad: 0.01    # joint-space spacing of the checked states on a motion
  path_clearance_m: 0.01       # arm and hand capsules keep this from the table and objects
  path_limit_margin_rad: 0.02  # joint-limit margin of a valid configuration
  path_range_rad: 0.0          # RRT-Connect extension length (0: OMPL's default)
  path_goal_ik_attempts: 16    # IK seeds tried for a valid pre-grasp configuration
  path_goal_ik_budget_s: 0.02  # per IK attempt, thread CPU time
