# Franka Emika Panda (FER). Numeric parameters only, from the published sources:
#  - modified (Craig) DH table: Franka documentation / franka_description kinematics.yaml
#    (frames coincide with the URDF's link1..link7), flange d = 0.107 m;
#  - joint limits and velocities: franka_description robots/fer/joint_limits.yaml (Apache-2.0);
#    acceleration limits: Franka datasheet (15, 7.5, 10, 12.5, 15, 20, 20 rad/s^2);
#  - self-collision capsules: franka_description robots/common/franka_arm.xacro and
#    end_effectors/common/franka_hand.xacro `collision_capsule` (centre, direction, length,
#    radius), converted to segment endpoints in the link frame (link7's *_sc frame is
#    rotated Rz(pi/4), applied below); safety_distance 0.03 m as the fer xacro passes it.
#  - check poses: q = 0 flange at (0.088, 0, 0.926); ready flange at (0.307, 0, 0.590).
name: panda
dh_convention: modified        # T_{i-1,i} = Rx(alpha) Tx(a) Rz(theta) Tz(d), theta = sign*q + offset
joints:
  - {a_m: 0.0,     d_m: 0.333, alpha_rad:  0.0,                theta_offset_rad: 0, theta_sign: 1, lower_rad: -2.8973, upper_rad: 2.8973, max_velocity_rad_s: 2.175, max_acceleration_rad_s2: 15.0}
  - {a_m: 0.0,     d_m: 0.0,   alpha_rad: -1.5707963267948966, theta_offset_rad: 0, theta_sign: 1, lower_rad: -1.7628, upper_rad: 1.7628, max_velocity_rad_s: 2.175, max_acceleration_rad_s2: 7.5}
  - {a_m: 0.0,     d_m: 0.316, alpha_rad:  1.5707963267948966, theta_offset_rad: 0, theta_sign: 1, lower_rad: -2.8973, upper_rad: 2.8973, max_velocity_rad_s: 2.175, max_acceleration_rad_s2: 10.0}
  - {a_m: 0.0825,  d_m: 0.0,   alpha_rad:  1.5707963267948966, theta_offset_rad: 0, theta_sign: 1, lower_rad: -3.0718, upper_rad: -0.0698, max_velocity_rad_s: 2.175, max_acceleration_rad_s2: 12.5}
  - {a_m: -0.0825, d_m: 0.384, alpha_rad: -1.5707963267948966, theta_offset_rad: 0, theta_sign: 1, lower_rad: -2.8973, upper_rad: 2.8973, max_velocity_rad_s: 2.61, max_acceleration_rad_s2: 15.0}
  - {a_m: 0.0,     d_m: 0.0,   alpha_rad:  1.5707963267948966, theta_offset_rad: 0, theta_sign: 1, lower_rad: -0.0175, upper_rad: 3.7525, max_velocity_rad_s: 2.61, max_acceleration_rad_s2: 20.0}
  - {a_m: 0.088,   d_m: 0.0,   alpha_rad:  1.5707963267948966, theta_offset_rad: 0, theta_sign: 1, lower_rad: -2.8973, upper_rad: 2.8973, max_velocity_rad_s: 2.61, max_acceleration_rad_s2: 20.0}
# Fixed transform from the last joint frame to the flange (modified DH row "flange").
flange: {a_m: 0.0, d_m: 0.107, alpha_rad: 0.0}
# Named frames relative to the flange: xyz [m], rpy [rad] (roll-pitch-yaw, R = Rz Ry Rx).
frames:
  hand:   {parent: flange, xyz_m: [0, 0, 0],      rpy_rad: [0, 0, -0.7853981633974483]}
  tool:   {parent: flange, xyz_m: [0, 0, 0.1034], rpy_rad: [0, 0, -0.7853981633974483]}
  # Assumed wrist camera (D435-style) on the hand, optical axis along the hand's z;
  # not a published value: calibrate it (probgrasp calib) for a real setup.
  camera: {parent: flange, xyz_m: [0.0459619, -0.0459619, 0.04], rpy_rad: [0, 0, -0.7853981633974483]}
gripper: panda_hand            # configs/grippers/panda_hand.yaml (the Franka Hand on the flange)
ready_rad: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
# Pose uncertainty for hand-eye calibration (probgrasp handeye --robot panda): the published
# ISO 9283 pose repeatability +-0.1 mm (Franka datasheet); rotation not published:
# 0.1 mm over a 0.2 m wrist lever = 5e-4 rad.
pose_repeatability_m: 1.0e-4
pose_repeatability_rad: 5.0e-4
capsule_padding_m: 0.03        # safety_distance added to every capsule radius
capsules:
  - {name: link0,  frame: link0, p0_m: [-0.09, 0, 0.06],  p1_m: [-0.06, 0, 0.06],  radius_m: 0.06}
  - {name: link1,  frame: link1, p0_m: [0, 0, -0.333],    p1_m: [0, 0, -0.05],     radius_m: 0.06}
  - {name: link2,  frame: link2, p0_m: [0, 0, -0.06],     p1_m: [0, 0, 0.06],      radius_m: 0.06}
  - {name: link3,  frame: link3, p0_m: [0, 0, -0.22],     p1_m: [0, 0, -0.07],     radius_m: 0.06}
  - {name: link4,  frame: link4, p0_m: [0, 0, -0.06],     p1_m: [0, 0, 0.06],      radius_m: 0.06}
  - {name: link5a, frame: link5, p0_m: [0, 0, -0.31],     p1_m: [0, 0, -0.21],     radius_m: 0.06}
  - {name: link5b, frame: link5, p0_m: [0, 0.08, -0.20],  p1_m: [0, 0.08, -0.06],  radius_m: 0.025}
  - {name: link6,  frame: link6, p0_m: [0, 0, -0.07],     p1_m: [0, 0, 0.01],      radius_m: 0.05}
  - {name: link7a, frame: link7, p0_m: [0, 0, -0.06],     p1_m: [0, 0, 0.08],      radius_m: 0.04}
  - {name: link7b, frame: link7, p0_m: [0.0388909, 0.0388909, 0.082], p1_m: [0.0459619, 0.0459619, 0.082], radius_m: 0.03}
  - {name: hand_a, frame: hand,  p0_m: [0, -0.05, 0.04],  p1_m: [0, 0.05, 0.04],   radius_m: 0.04}
  - {name: hand_b, frame: hand,  p0_m: [0, -0.05, 0.10],  p1_m: [0, 0.05, 0.10],   radius_m: 0.02}
# Pairs MoveIt checks for these capsules (README "Robot facts"): links 0-2 vs 5-7, 3 vs 7,
# hand vs 0-3. Entries are capsule-name prefixes; every capsule matching each side is paired.
collision_pairs:
  - [link0, link5]
  - [link0, link6]
  - [link0, link7]
  - [link1, link5]
  - [link1, link6]
  - [link1, link7]
  - [link2, link5]
  - [link2, link6]
  - [link2, link7]
  - [link3, link7]
  - [hand, link0]
  - [hand, link1]
  - [hand, link2]
  - [hand, link3]
