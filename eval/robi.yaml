# The ROBI scenes with ground-truth ("sprayed") depth, evaluated as in thesis 3.3.1
# (Tables 3-5, Fig 28):  probgrasp eval eval/robi.yaml --robi-root /data/ROBI --out robi.json
#
# ROBI itself is not shipped (download it from the ROBI website; layout in
# datasets/robi/ROBI_Dataset_Structure.txt). Each scene below becomes
#   noisy: robi:ROOT/OBJECT/Scene_N?sensor=Ensenso
#   GT:    robi:ROOT/OBJECT/Scene_N?gt=1&sensor=Ensenso
# CHECK AGAINST YOUR DOWNLOAD: the thesis does not list the scenes or the object ->
# category grouping (it takes the three categories from Yang, Li & Waslander 2021). The
# grouping and the scene numbers below are this toolkit's reading of the ROBI toolkit
# README (ground-truth depth for scenes 1-9, see io::robiGtViewToSensorView) and are an
# assumption: edit them, and list only scenes that have GT_Depth_Raw/.
description: ROBI scenes with ground-truth depth (Ensenso), thesis Table 3 settings
root: ../datasets/robi             # relative to this file (holds ROBI's cam/ files); --robi-root overrides
sensor: Ensenso                    # ROBI sensor folder (GT depth exists for Ensenso only)
noisy_views: all                   # all | gt_subset (fuse only noisy views that have a GT view)

fusion:                  # Table 3 (units in the key names; normalized = units of xi, note 2)
  voxel_size_m: 0.0005   # 0.5 mm
  truncation_m: 0.0015   # xi = 1.5 mm
  tau0_sq_normalized: 0.8  # initial tau^2 estimate (units of truncation_m)
  v0_normalized: 0.8       # initial v (units of truncation_m)
  weight_threshold: 3    # W_thr for bylow-*, traditional, open3d (J. Yang et al. 2021)
  sensor: ensenso        # NOT Halmetschlager-Funek's fitted N35 model: the theoretical stereo error of eq 37 (sigma_d = 0.1 px, ROBI camera file) plus a rescaled Ahn angular term (configs/sensors/ensenso.yaml)
  allocation: sparse

metrics:                 # Table 3
  inlier_threshold_m: 0.002   # 2 mm
  object_distance_m: 0.01     # 1 cm

categories:              # object -> Table 4 row (assumed grouping, see above)
  Zigzag: large_size
  Gear: large_size
  Eye_bolt: complex_shape
  Tube_fitting: complex_shape
  D-Sub_connector: complex_shape
  Chrome_screw: high_gloss
  DIN_connector: high_gloss

scenes:                  # bin: full (106 views in ROBI) | low (68 views)
  - {object: Zigzag,          scene: 1, bin: full}
  - {object: Zigzag,          scene: 6, bin: low}
  - {object: Gear,            scene: 1, bin: full}
  - {object: Gear,            scene: 6, bin: low}
  - {object: Eye_bolt,        scene: 1, bin: full}
  - {object: Eye_bolt,        scene: 6, bin: low}
  - {object: Tube_fitting,    scene: 1, bin: full}
  - {object: Tube_fitting,    scene: 6, bin: low}
  - {object: D-Sub_connector, scene: 1, bin: full}
  - {object: D-Sub_connector, scene: 6, bin: low}
  - {object: Chrome_screw,    scene: 1, bin: full}
  - {object: Chrome_screw,    scene: 6, bin: low}
  - {object: DIN_connector,   scene: 1, bin: full}
  - {object: DIN_connector,   scene: 6, bin: low}
