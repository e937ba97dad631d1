# synth:tabletop -- an object on a table for grasping (lib/synth/README.md, datasets/README.md).
# These are the compiled-in defaults (lib/synth/src/tabletop_params.cpp; a test keeps
# them equal). Use a modified copy with `synth:tabletop?config=FILE.yaml&...`.
# World = robot base frame, z up; the target stands at (target.x_m, target.y_m) on the table top.
table:                    # a thin box whose top face is the plane z = top_z_m
  size_x_m: 1.0
  size_y_m: 1.0
  thickness_m: 0.03
  top_z_m: 0.0
  centre_x_m: 0.5
  centre_y_m: 0.0
target:
  x_m: 0.5
  y_m: 0.0
shapes:                   # procedural objects (object=box|cylinder|sphere|superquadric), standing upright
  box_size_x_m: 0.05      # narrower than the Panda hand's 0.08 m opening across x and y
  box_size_y_m: 0.06
  box_size_z_m: 0.12
  cylinder_radius_m: 0.03
  cylinder_height_m: 0.12
  sphere_radius_m: 0.035
  superquadric_half_x_m: 0.03
  superquadric_half_y_m: 0.025
  superquadric_half_z_m: 0.05
  superquadric_e1: 0.4    # exponents [1]: 1 = ellipsoid, towards 0 = box
  superquadric_e2: 0.4
distractors:              # objects=K adds K-1 random procedural shapes around the target
  scale_min: 0.6          # size factor [1] of the kind's shape above, uniform in [min, max]
  scale_max: 1.0
  gap_m: 0.02             # clearance between footprint circles
  ring_m: 0.12            # placed within this distance beyond the clearance from the target
cameras:                  # hemisphere around the target's bbox centre (THESIS-NOTES 9)
  views: 16               # Table 9: 16 view candidates
  theta_min_deg: 15       # polar angle from the vertical, stratified over [min, max]
  theta_max_deg: 60
  distance_min_m: 0.40
  distance_max_m: 0.60
  frame_period_s: 0.2     # timestamps 0.2 s apart (5 Hz, Table 9's policy rate) with one frame per view
  frames_per_view: 1      # sensor frames recorded while dwelling at a view [1], own noise each
  sensor_rate_hz: 30      # their spacing; a view lasts max(frame_period_s, frames_per_view / rate) [s]
camera:                   # D435-like; resolution=1280x720 uses 1.5 x focal_vga_px
  focal_vga_px: 615.0     # fx = fy at 640x480
  depth_unit_m: 1.0e-4    # 0.1 mm per count
  max_render_depth_m: 3.0
workspace:                # suggested fusion bounds (Table 9: 0.3 m TSDF cube)
  size_m: 0.3             # x, y centred on the target's bbox centre
  below_table_m: 0.03     # z from table top - below_table_m to that + size_m
noise:                    # sensor::DepthNoiseParams; the D435 model (Ahn et al. 2019, note 4) is the noise
  max_incidence_deg: 85   # thesis 3.3.2
  max_sigma_m: 0          # 0 = off
  min_depth_m: 0
  quantize: true          # to camera.depth_unit_m
  edge_smearing:          # mixed pixels at depth discontinuities (as synth:bin)
    enabled: true
    jump_m: 0.002
    slope_factor: 2.0
    width_px: 1
    max_weight: 0.5
    probability: 1.0
  materials:              # 0 = table, 1 = objects: no surface noise beyond the sensor model
    - {name: table,  tau_abs_m: 0, tau_rel: 0, dropout_prob: 0, specular_dropout_prob: 0, specular_lobe_deg: 10}
    - {name: object, tau_abs_m: 0, tau_rel: 0, dropout_prob: 0, specular_dropout_prob: 0, specular_lobe_deg: 10}
