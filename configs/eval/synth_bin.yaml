# Fusion and metric settings for the embedded synth:bin scenes (`probgrasp eval` without
# SPEC). Same keys as eval/robi.yaml; only `fusion` and `metrics` are read from here (the
# scenes are synth::standardBinScenes()).
description: embedded synth:bin scenes (half-resolution Ensenso-like camera)
fusion:
  voxel_size_m: 0.0005   # Table 3: 0.5 mm
  truncation_m: 0.0015   # Table 3: xi = 1.5 mm
  tau0_sq_normalized: 0.8   # Table 3: initial tau^2 estimate (units of truncation_m)
  v0_normalized: 0.8        # Table 3: initial v (units of truncation_m)
  weight_threshold: 3
  allocation: sparse
metrics:
  inlier_threshold_m: 0.002
  object_distance_m: 0.01
