# Fusion parameters for ROBI scenes and synth:bin (thesis Table 3). Units are in the key
# names; "normalized" = in units of the truncation distance xi (THESIS-NOTES note 2).
fusion:
  voxel_size_m: 0.0005            # Table 3: 0.5 mm
  truncation_m: 0.0015            # Table 3: xi = 1.5 mm
  tau0_sq_normalized: 0.8         # Table 3: initial tau^2 estimate
  v0_normalized: 0.8              # Table 3: initial v
  weight_threshold: 3             # W_thr for bylow-*, traditional, open3d (3.3.1, note 6)
  sigma_threshold_normalized: -1  # < 0: "about three measurements" at reference_depth_m (note 5)
  reference_depth_m: 0.5          # depth where the default sigma threshold is evaluated
  reference_incidence_deg: 30     # incidence angle of that evaluation
  # max_incidence_deg, min_depth_m, max_depth_m: from the sensor config (configs/sensors;
  # Ensenso 85 deg, 0.1-2.0 m), so that a bag (D435) or a TUM recording (Kinect) gets its
  # sensor's range; set them here or give --depth-range to override.
  sensor: ensenso                 # noise model for proposed / sensor-model
  allocation: sparse              # block-sparse volume (blocks allocated on touch)
  memory_limit_gb: 8
  # ICP pose refinement (thesis 2.2.4, eq 16-17; `--refine-poses`): frame-to-model
  # point-to-plane ICP against a ray cast of the volume so far.
  refine_poses: none              # none | icp
  icp_iterations: 2               # linearised steps per frame, 1-3
  icp_max_distance_m: 0.01        # pairs farther apart are rejected
  icp_max_normal_angle_deg: 30    # pairs whose normals differ more are rejected
  icp_min_inliers: 300            # fewer accepted pairs: the pose is left unchanged
  icp_pixel_stride: 2             # every n-th pixel per image axis [px]
