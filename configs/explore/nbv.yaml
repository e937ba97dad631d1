# Next-best-view planning (thesis 4.3, lib/explore/README.md). These are the compiled-in
# defaults (explore::PlannerParams, explore::defaultSensorIntrinsics; a test keeps them
# equal). `probgrasp nbv` reads this file unless --explore-config names another; a
# --config file's `explore:` section and the command-line flags override it.
#
# View candidates C = Theta x Phi x r (eq 61, THESIS-NOTES note 9): on a hemisphere over the
# target bbox centre, optical axis to the centre, image x along rising phi.
theta_deg: [15, 30]       # polar angles from the vertical [deg] (Table 9)
phi_count: 8              # azimuths phi_k = phi_offset_deg + k * 360 / phi_count, k = 1..phi_count [1]
phi_offset_deg: 0         # [deg]
# Radius rule: r = half the bbox diagonal + min_range_m + range_margin_m, so the gap between
# the box and the sphere exceeds the camera's minimum range.
min_range_m: 0.25         # D435 minimum depth [m]
range_margin_m: 0.01      # keeps that gap strictly greater [m]
radius_m: 0               # > 0: a fixed sphere radius instead of the rule [m]
# Voxels are counted in the target bbox grown by this on every side [m]; < 0 = the volume's
# truncation distance, so the positive band around the object (Fig 35, r1) is counted.
bbox_padding_m: -1
# Visible voxels (Alg 3-4): rays of the sensor image scaled by this factor (thesis and
# Breyer et al. 2022: one tenth of the sensor's resolution).
resolution_factor: 0.1    # [1]
step_voxels: 1            # Alg 4 march step along a ray [voxels]
# Information gain (eq 67-68): entropies of the posterior variance 1 / (W + 1/sigma0^2) of
# mu under a Gaussian prior; never-observed voxels have sigma0^2 (lib/explore/README.md).
prior_variance_normalized: 1   # sigma0^2 [normalized t^2]: sigma0 = one truncation distance
# Utility (eq 69): U = (1 - gamma) H / sum|H| - gamma g / sum|g|.
gamma: 0.05               # cost weight [1]
check_all_reachability: true   # IK for every candidate (false: only until the best reachable one)
# The camera the candidates cast rays for (D435 depth at 640x480, configs/synth/tabletop.yaml).
sensor:
  width_px: 640
  height_px: 480
  fx_px: 615.0
  fy_px: 615.0
  cx_px: 319.5
  cy_px: 239.5
