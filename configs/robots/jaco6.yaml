# Kinova Jaco 2, 6-DOF 60-degree wrist (j2n6s300). Classic DH from the kinova-ros driver:
# a = [0, 0.41, 0, 0, 0, 0]; d = [0.2755, 0, -0.0098, -0.2501, -0.0856, -0.2028];
# alpha = [pi/2, pi, pi/2, pi/3, pi/3, pi]; theta = [-q1, q2 - pi/2, q3 + pi/2, q4, q5 - pi, q6 + pi/2].
# Limits: joint 2 47-313 deg, joint 3 19-341 deg, others continuous (+-2 pi); speeds
# 36 deg/s (1-3), 48 deg/s (4-6); acceleration limits assumed (1 rad/s^2).
# Capsules generated along the DH links (no published model).
# The wrist rows from Kinova's lengths (D3 = 0.2073, D4 = D5 = 0.0741, D6 = 0.160,
# aa = 30 deg, r = sin(aa)/sin(2 aa)): d4 = -(D3 + r D4), d5 = -r (D4 + D5),
# d6 = -(r D5 + D6), unrounded (the driver prints -0.2501, -0.0856, -0.2028).
# D6 = 0.160 m is wrist to hand centre, so the last row ends at the centre of the hand: `flange` (and `tool`) is the hand centre. No
# gripper config for the KG-3: no `gripper` key, grasp planning refused.
name: jaco6
dh_convention: classic
joints:
  - {a_m: 0.0,  d_m: 0.2755,  alpha_rad: 1.5707963267948966, theta_offset_rad: 0,                   theta_sign: -1, lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0.41, d_m: 0.0,     alpha_rad: 3.141592653589793,  theta_offset_rad: -1.5707963267948966, theta_sign: 1,  lower_rad: 0.8203047484373349, upper_rad: 5.462880558742251, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0.0,  d_m: -0.0098, alpha_rad: 1.5707963267948966, theta_offset_rad: 1.5707963267948966,  theta_sign: 1,  lower_rad: 0.3316125578789226, upper_rad: 5.951572749300664, max_velocity_rad_s: 0.6283185, max_acceleration_rad_s2: 1.0}
  - {a_m: 0.0,  d_m: -0.25008165494695130, alpha_rad: 1.0471975511965976, theta_offset_rad: 0,                   theta_sign: 1,  lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.8377580, max_acceleration_rad_s2: 1.0}
  - {a_m: 0.0,  d_m: -0.08556330989390253, alpha_rad: 1.0471975511965976, theta_offset_rad: -3.141592653589793,  theta_sign: 1,  lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.8377580, max_acceleration_rad_s2: 1.0}
  - {a_m: 0.0,  d_m: -0.20278165494695127, alpha_rad: 3.141592653589793,  theta_offset_rad: 1.5707963267948966,  theta_sign: 1,  lower_rad: -6.283185307179586, upper_rad: 6.283185307179586, max_velocity_rad_s: 0.8377580, max_acceleration_rad_s2: 1.0}
flange: {a_m: 0.0, d_m: 0.0, alpha_rad: 0.0}
frames:
  tool:   {parent: flange, xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}      # the hand centre (D6 is in the DH table)
  camera: {parent: flange, xyz_m: [0, 0.07, 0.03], rpy_rad: [0, 0, 0]}
ready_rad: [4.71, 2.62, 1.57, 4.71, 0.0, 3.14]   # Kinova home-like pose (assumed)
capsule_padding_m: 0.01
auto_capsules: {radius_m: 0.045, min_index_gap: 3}
