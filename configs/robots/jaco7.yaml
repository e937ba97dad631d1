# Kinova Jaco 2, 7-DOF spherical wrist (j2s7s300). Classic DH from the kinova-ros driver
# (D1=0.2755, D2=D3=0.205, D4=0.2073, D5=D6=0.1038, D7=0.160, e2=0.0098); limits in the
# Kinova angle convention (joints 1, 3, 5, 7 continuous, modelled as +-2 pi); speeds
# 36 deg/s (joints 1-4) and 48 deg/s (5-7). Acceleration limits are assumed (1 rad/s^2).
# No published capsule model exists: capsules are generated along the DH links
# (auto_capsules) with the radii below; a crude model, see lib/robot/README.md.
# The last row's d = -(D6 + D7) ends at the centre of the hand (D7 = 0.160 m, wrist to
# hand centre), so `flange` (and `tool`) is the hand centre: no further tool offset.
# Kinova's 7-DOF base frame has z pointing DOWN (d1 = -D1, theta1 = -q1): heights above
# the base are negative z (candle pose q = (0, pi, 0, pi, 0, pi, 0): hand centre at
# (0, -e2, -1.2604)). No gripper config exists for the KG-3 hand: no `gripper` key, so
# grasp planning with this robot is refused (robot::mountedGripper).
name: jaco7
dh_convention: classic         # T_{i-1,i} = Rz(theta) Tz(d) Tx(a) Rx(alpha), theta = sign*q + offset
joints:
  - {a_m: 0, d_m: -0.2755,  alpha_rad: 1.5707963267948966, theta_offset_rad: 0, theta_sign: -1, lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0, d_m: 0.0,      alpha_rad: 1.5707963267948966, theta_offset_rad: 0, theta_sign: 1,  lower_rad: 0.8203047484373349, upper_rad: 5.462880558742251, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0, d_m: -0.41,    alpha_rad: 1.5707963267948966, theta_offset_rad: 0, theta_sign: 1,  lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0, d_m: -0.0098,  alpha_rad: 1.5707963267948966, theta_offset_rad: 0, theta_sign: 1,  lower_rad: 0.5235987755982988, upper_rad: 5.759586531581287, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0, d_m: -0.3111,  alpha_rad: 1.5707963267948966, theta_offset_rad: 0, theta_sign: 1,  lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.8377580, max_acceleration_rad_s2: 1.0}
  - {a_m: 0, d_m: 0.0,      alpha_rad: 1.5707963267948966, theta_offset_rad: 0, theta_sign: 1,  lower_rad: 1.1344640137963142, upper_rad: 5.148721293383272, max_velocity_rad_s: 0.8377580, max_acceleration_rad_s2: 1.0}
  - {a_m: 0, d_m: -0.2638,  alpha_rad: 3.141592653589793,  theta_offset_rad: 0, theta_sign: 1,  lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.8377580, max_acceleration_rad_s2: 1.0}
flange: {a_m: 0.0, d_m: 0.0, alpha_rad: 0.0}
frames:
  tool:   {parent: flange, xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}      # the hand centre (D7 is in the DH table)
  camera: {parent: flange, xyz_m: [0, 0.07, 0.03], rpy_rad: [0, 0, 0]} # assumed mount
ready_rad: [0.0, 2.9, 0.0, 1.3, 4.2, 1.4, 0.0]   # Kinova "home"-like pose (assumed)
capsule_padding_m: 0.01
auto_capsules: {radius_m: 0.045, min_index_gap: 3}
