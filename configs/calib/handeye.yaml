# Defaults of `probgrasp handeye` (pass with --config; command-line flags win).
handeye:
  method: tsai              # closed-form start: tsai | park | horaud | andreff | daniilidis
  mode: eye-in-hand         # eye-in-hand (camera on the flange) | eye-to-hand (camera fixed)
  refine: true              # joint Ceres refinement of X and Y on reprojection error
  refine_intrinsics: false  # also refine fx fy cx cy [px]
  max_iterations: 200       # Ceres iterations
  min_images: 3             # fewest usable views
  min_rotation_axis_spread: 0.02  # reject one-axis robot motion: sqrt(l2/l1) of the relative rotation vectors' scatter
  choose: auto              # auto (leave-one-view-out check) | closed-form | refined
  # robot: panda            # configs/robots/NAME.yaml pose_repeatability_m / _rad set the robot sigmas
  robot_position_sigma_m: 1.0e-4    # robot flange position uncertainty, 1 sigma [m] (0 = exact)
  robot_rotation_sigma_deg: 0.0286  # robot flange rotation uncertainty, 1 sigma [deg]
  pixel_sigma_px: 0         # image noise [px]; 0 = from the PnP residuals
  huber_sigmas: 3.0         # Huber loss threshold [pixel sigmas]; 0 = least squares
  min_views_intrinsics: 12  # refine_intrinsics refused below this many views
  max_intrinsics_rel_sigma: 0.01    # ... or when fx / fy are determined worse than this [1]
