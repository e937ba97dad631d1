# Franka Emika Panda hand (franka_description end_effectors/common/franka_hand.xacro, the
# copy in datasets/robots/panda/description) as boxes for the grasp planner.
#
# Frames. The xacro's hand frame sits on the flange rotated Rz(-pi/4) (datasets/README.md
# "Robot facts"); hand_tcp is +0.1034 m along the hand's z (xacro tcp_xyz). The planner's TCP
# frame (lib/grasp/include/probgrasp/grasp/gripper.hpp) is that hand_tcp frame: +z approach,
# +y the closing axis (finger_joint1 moves the left finger along +y, finger_joint2 is the
# same joint rotated Rz(pi), so the right finger moves along -y), x = y cross z.
# Every box below is in the TCP frame: z_tcp = z_hand - 0.1034 m; finger frames sit at the
# finger joints, z_hand = 0.0584 m (xacro finger_joint1 origin), so z_tcp = z_finger - 0.045 m.
# rpy_rad is roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), as in the URDF and configs/robots.
name: panda_hand
max_opening_m: 0.08                # finger_joint1 upper limit 0.04 m per finger, two fingers
finger_contact_length_m: 0.0185    # rubber tip box, z size 18.5e-3 (along the approach)
finger_pad_width_m: 0.0175         # rubber tip box, x size 17.5e-3
finger_thickness_m: 0.0152         # rubber tip box, y size 15.2e-3 (outside the contact face)
# Mount on the robot flange: the xacro hand_joint is fixed on the flange with rpy_ee =
# (0, 0, -pi/4) (the fer arm passes it), then tcp_xyz (0, 0, 0.1034) in the hand frame,
# which equals (0, 0, 0.1034) in the flange frame since the rotation is about z.
T_flange_tcp:
  xyz_m: [0.0, 0.0, 0.1034]
  rpy_rad: [0.0, 0.0, -0.7853981633974483]
# The hand body, fixed in the TCP frame, covering the hand's collision mesh
# (datasets/robots/panda/meshes/collision/hand.stl, a copy of franka_description's; test
# Gripper.PandaPalmBoxCoversTheHandMesh checks every vertex):
#  - hand.stl (hand frame = TCP frame + 0.1034 m along z): x +-0.0317, y -0.1040 .. +0.1005,
#    z_tcp -0.1294 .. -0.0375. The xacro's first self-collision capsule (radius 0.04 m along
#    the hand's y at z_hand = 0.04, i.e. z_tcp -0.1034 .. -0.0234, x +-0.04) is covered too.
#    Box: x +-0.04, y +-0.106, z_tcp -0.131 .. -0.0234.
# The wrist (link7.stl, link7 = flange - 0.107 m along z (robots_fer_kinematics.yaml joint8):
# in the TCP frame x +-0.0439, y -0.0539 .. +0.0880, z_tcp -0.1585 .. -0.1035; every vertex
# lies within 0.1 m of the flange) is NOT in the eq 108 volume: a box there reaches 0.16 m
# behind the TCP, beyond the 0.3 m fused workspace cube of the simulation (Table 9) for
# every side approach, and eq 108 reads outside the volume as occupied, so every grasp of
# the synth:tabletop replays failed. It is the `wrist` box below, checked like the arm's
# capsules (against the support plane and the known occupied voxels; test
# Gripper.PandaHandAndWristBoxesCoverTheMeshesNearTheFlange). With --robot the arm check
# covers links 2 .. 6.
# The second hand capsule (z_hand 0.08 .. 0.12) is the coarse envelope of the two
# fingertips: it contains the TCP and the gap between the pads, where the object goes, so
# as a palm box it would make every grasp collide; the finger boxes below are the detailed
# geometry it stands for in self-collision checks and replace it here.
palm:
  - {name: hand_body, centre_m: [0.0, 0.0, -0.0772],  rpy_rad: [0.0, 0.0, 0.0], size_m: [0.08, 0.212, 0.1076]}
# The +y (left) finger's collision boxes at opening 0 (xacro leftfinger link: origin =
# (x, y, z_finger - 0.045) in the TCP frame, size as printed). The -y (right) finger is the
# mirror image y -> -y (the xacro's rightfinger link is the same boxes under Rz(pi), with the
# diagonal box's roll negated, which is that mirror). Each finger moves by opening / 2.
fingers:
  - {name: screw_mount,     centre_m: [0.0, 0.0185,  -0.034],   rpy_rad: [0.0, 0.0, 0.0],                size_m: [0.022,  0.015,  0.020]}
  - {name: carriage_sledge, centre_m: [0.0, 0.0068,  -0.0428],  rpy_rad: [0.0, 0.0, 0.0],                size_m: [0.022,  0.0088, 0.0038]}
  - {name: diagonal_finger, centre_m: [0.0, 0.0159,  -0.01665], rpy_rad: [0.5235987755982988, 0.0, 0.0], size_m: [0.0175, 0.007,  0.0235]}
  # Rubber tip: centre y 7.58e-3, half thickness 7.6e-3, so its contact face is at
  # y = -0.02 mm at opening 0, i.e. at +-opening/2 (the pads touch when closed); its z
  # range -0.009 .. +0.0095 m straddles the TCP.
  - {name: rubber_tip,      centre_m: [0.0, 0.00758, 0.00025],  rpy_rad: [0.0, 0.0, 0.0],                size_m: [0.0175, 0.0152, 0.0185]}
# The wrist near the hand, TCP frame (see above): link7.stl's bounds plus 1 mm.
wrist:
  - {name: link7,           centre_m: [0.0, 0.01705, -0.1310],  rpy_rad: [0.0, 0.0, 0.0],                size_m: [0.0898, 0.1439, 0.0570]}
