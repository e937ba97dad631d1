# `probgrasp sim --setup clutter` (thesis 5.4, Table 9; THESIS-NOTES note 18). Units in the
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
  clutter_half_extent_m: [0.12, 0.12]
  clutter_objects: 4           # Breyer et al. 2022: four upright objects
  density_kg_m3: 250.0         # 32-184 g: below the 2 N that 10 N at friction 0.1 carries
start_view:
  theta_deg: 50.0              # polar angle from the vertical
  phi_deg: 180.0               # azimuth: from the robot's side
  distance_m: 0.45
  theta_jitter_deg: 5.0
  phi_jitter_deg: 10.0
  distance_jitter_m: 0.03
