# Camera intrinsics of this set, in the format `probgrasp handeye --intrinsics` reads
# (lib/calib readCameraIntrinsics): the nominal values the origin project states for its
# 640x480 images (also under intrinsics: in cal_data.yaml). No lens distortion: the key
# `distortion: [k1, k2, p1, p2, k3]` is omitted, so the detected points are used as they are.
fx: 550.0   # [px]
fy: 550.0   # [px]
cx: 320.0   # [px]
cy: 240.0   # [px]
width: 640  # [px]
height: 480 # [px]
