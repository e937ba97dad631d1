# configs/synth/bin.yaml with the sensor noise off (bench/tracking: the noise-free hand-held
# runs use the spec's gt=1 recording, which then carries no noise at all).
# synth:bin -- the embedded ROBI-like bin-picking scenes (datasets/synth.md).
# These are the compiled-in defaults (lib/synth/src/bin_params.cpp; a test keeps them
# equal). Use a modified copy with `synth:bin?config=FILE.yaml&...`.
bin:                      # open-top box standing on z = 0, centred at the origin
  outer_x_m: 0.20
  outer_y_m: 0.15
  outer_z_m: 0.05
  wall_m: 0.005
parts:                    # gears, hex screws, superquadrics, cylinders, boxes
  count_full: 60          # parts dropped into the full bin
  count_low: 12           # ... into the low bin
  min_size_m: 0.01        # largest extent of a part, uniform in [min, max]
  max_size_m: 0.04
settling:                 # Bullet rigid-body drop, fixed time step
  time_s: 2.5
  time_step_s: 0.004166666666666667   # 1/240 s
  friction: 0.5
  restitution: 0.1
cameras:                  # view sphere around the bin centre (ROBI: 45-90 deg elevation)
  views_full: 16          # ROBI full bins: 106 views, low bins 68 (ratio kept, fewer views)
  views_low: 10
  elevation_min_deg: 45
  elevation_max_deg: 90
  distance_min_m: 0.40
  distance_max_m: 0.60
  look_at_height_m: 0.015 # view-sphere centre above the bin floor
camera:                   # Ensenso N35 of ROBI (cam/Ensenso_DEPTH.yml); resolution=half halves f
  focal_full_px: 1083.097046
  depth_unit_m: 3.125e-5  # 0.03125 mm per count
  max_render_depth_m: 2.0
noise:                    # sensor::DepthNoiseParams (lib/sensor/include/probgrasp/sensor/depth_noise.hpp)
  gaussian: false
  material_noise: false
  max_incidence_deg: 85   # thesis 3.3.2
  max_sigma_m: 0          # stereo confidence threshold on the total sigma; 0 = off
  min_depth_m: 0
  quantize: true          # to depth_unit_m; counts beyond 16 bits invalid
  edge_smearing:          # mixed pixels at depth discontinuities
    enabled: false
    jump_m: 0.002         # + slope_factor * d * (z / f) * tan(theta): more than the surface slope explains
    slope_factor: 2.0
    width_px: 1
    max_weight: 0.5       # w ~ U(0, max_weight): z = (1 - w) z_own + w z_other
    probability: 1.0
  # tau_m(z) = tau_abs_m + tau_rel * sigma(z, 0), added in quadrature to sigma(z, theta).
  # tau_rel from thesis Table 2 (D435 at 1.5 m), excess over the most diffuse material of
  # the same study: sqrt(s_m^2 - s_base^2) / s_base. Dropouts: assumptions (datasets/synth.md).
  materials:
    - {name: bin,    tau_abs_m: 0, tau_rel: 1.118, dropout_prob: 0.0,  specular_dropout_prob: 0.0, specular_lobe_deg: 10}
    - {name: matte,  tau_abs_m: 0, tau_rel: 1.118, dropout_prob: 0.0,  specular_dropout_prob: 0.0, specular_lobe_deg: 10}  # paper 3 mm vs textiles 2 mm
    - {name: glossy, tau_abs_m: 0, tau_rel: 1.586, dropout_prob: 0.02, specular_dropout_prob: 0.2, specular_lobe_deg: 10}  # plastic 15 mm vs cement 8 mm
    - {name: chrome, tau_abs_m: 0, tau_rel: 5.916, dropout_prob: 0.05, specular_dropout_prob: 0.5, specular_lobe_deg: 10}  # aluminium 12 mm vs textiles 2 mm
