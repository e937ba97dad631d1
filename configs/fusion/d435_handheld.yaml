# Fusion preset `d435-handheld`: a RealSense D435 moved by hand (a bag without a robot),
# objects and tables at 0.3-2 m. Units are in the key names; "normalized" = in units of the
# truncation distance xi (THESIS-NOTES note 2). Not a thesis table: chosen for the scale.
fusion:
  voxel_size_m: 0.005             # 5 mm: KinectFusion's scale; a 2 m cube is 400^3 voxels (sparse)
  truncation_m: 0.015             # 3 voxels; about 2.6 sigma of the D435 model (Ahn, note 4) at 1 m head-on
  tau0_sq_normalized: 0.81        # Table 9's priors (the thesis's D435 set-up), in xi units
  v0_normalized: 0.0375
  weight_threshold: 3             # W_thr for bylow-*, traditional, open3d (3.3.1, note 6)
  sigma_threshold_normalized: -1  # < 0: "about three measurements" at reference_depth_m (note 5)
  reference_depth_m: 1.0          # a hand-held scan's typical distance
  reference_incidence_deg: 30
  # max_incidence_deg, min_depth_m, max_depth_m: from the sensor (configs/sensors/d435.yaml:
  # 85 deg, 0.1-10 m); --depth-range to fuse less of the room.
  sensor: d435
  allocation: sparse
  memory_limit_gb: 8
