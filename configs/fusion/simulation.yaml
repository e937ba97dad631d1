# Fusion parameters of the closed-loop simulation (thesis Table 9, THESIS-NOTES note 18).
# Units are in the key names; "normalized" = in units of the truncation distance xi.
fusion:
  voxel_size_m: 0.00375           # Table 9: 0.3 m cube, 80 voxels per side
  truncation_m: 0.01125           # not in Table 9: 3 voxels (our choice)
  tau0_sq_normalized: 0.81        # Table 9: tau_0 = 0.9, read as tau (tau0^2 = 0.81)
  v0_normalized: 0.0375           # Table 9
  weight_threshold: 3
  sigma_threshold_normalized: -1
  reference_depth_m: 0.4
  reference_incidence_deg: 30
  max_incidence_deg: 85
  min_depth_m: 0.05
  max_depth_m: 1.5
  sensor: d435                    # the thesis's sensor (Ahn et al. 2019 model, note 4)
  allocation: dense               # 80^3 voxels: dense, so free space is marked in the whole frustum
  memory_limit_gb: 8
