# Defaults of `probgrasp handeye` (pass with --config; command-line flags win).
handeye:
  method: tsai              # closed-form start: tsai | park | horaud | andreff | daniilidis
  mode: eye-in-hand         # eye-in-hand (camera on the flange) | eye-to-hand (camera fixed)
  refine: true              # joint Ceres refinement of X and Y on reprojection error
  refine_intrinsics: false  # also refine fx fy cx cy [px]
  max_iterations: 200       # Ceres iterations
  min_images: 3             # fewest usable views
  min_rotation_axis_spread: 0.02  # reject one-axis robot motion: sqrt(l2/l1) of the relative rotation vectors' scatter
