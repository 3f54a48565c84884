# Centauro: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (Centauro: Apache-2.0, upstream
# github.com/ADVRHumanoids/iit-centauro-ros-pkg), found in the installed package.
# IIT's wheeled centaur: 4 legs of 6 joints (hip yaw, hip pitch, knee pitch, ankle pitch, ankle
# yaw, wheel) ending in wheels; a torso (yaw joint) carrying two 6-joint arms and a head (two
# joints), 39 moving joints, 117.118 kg.
# stance: the SRDF (robots/centauro_description/srdf/centauro.srdf) has no `standing` state;
# its `homing_balanced` state ("Balanced weight homing") is copied once here, every joint
# (radians, as written there). It puts the centre of mass over the wheels' centroid (2 mm
# behind it); the other state, `homing_nominal`, leaves it 83 mm ahead, so that the wave gait's
# body shift must move the base 0.17 m sideways and the legs run out of reach on slope-10deg.
# Its wheels lean slightly (axles 2 deg from level): placement levels them (see feet).
# joints on no leg (torso_yaw, j_arm1_1..6, j_arm2_1..6, d435_head_joint, velodyne_joint): held
# at these stance angles, part of the rigid body with the pelvis (placement and gaits move only
# the legs' joints); their masses count in the weight and the centre of mass, and their torques
# (what their motors must hold) are reported with the legs'.
# feet: each foot is a wheel (wheel: true). The frame is the wheel link (wheel_1..4, at the
# wheel centre on the axle of j_wheel_1..4); the radius 0.124 m is that of the wheel link's
# collision cylinder (radius 0.124, length 0.03), as the URDF's contact_1..4 frames say (0.26835
# m below ankle2 = 0.14435 m to the centre + 0.124 m). A ball of that radius about the centre is
# the quasi-static contact model of a stationary wheel whose axle is perpendicular to the
# terrain normal: the contact is the rim point below the centre, centre - r n; placement keeps
# each axle perpendicular to its normal (the ankle yaw and pitch orient the wheel). With 6
# joints (the wheel's turning nothing) for 4 conditions (the sole, the axle) each leg keeps one
# spare motion, resolved towards this stance (README, "Redundant legs").
# wheels braked: the contact force has a component along the rolling direction, which only a
# braked (locked) wheel resists; the quasi-static stance assumes every wheel braked, and the
# wheel joint's torque (r times that component) is the brake torque needed (URDF effort 35 N m).
# The URDF writes the wheel joints as revolute without lower/upper ("actually continuous"), which
# Pinocchio reads as limits [0, 0]: the braked wheel stays at its stance angle, 0.
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates. The wheel
# joint's zero-length segment takes the ankle link's section; the beam of the last segment runs
# from the wheel centre to the contact point (the wheel as a spoke of that section).
kind: urdf
name: centauro
description: IIT Centauro, wheeled quadruped-centaur with two arms, 4 x 6-DOF legs ending in braked wheels (example-robot-data; sections estimated)
provenance: URDF and homing_balanced pose from example-robot-data robots/centauro_description/urdf/centauro.urdf and robots/centauro_description/srdf/centauro.srdf; wheel radius from the URDF's wheel collision cylinder; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/centauro_description/urdf/centauro.urdf
feet:
  - {name: LF, frame: wheel_1, radius: 0.124, wheel: true}
  - {name: RF, frame: wheel_2, radius: 0.124, wheel: true}
  - {name: LH, frame: wheel_3, radius: 0.124, wheel: true}
  - {name: RH, frame: wheel_4, radius: 0.124, wheel: true}
stance:  # radians, from the SRDF `homing_balanced` state
  hip_yaw_1: -0.5
  hip_pitch_1: -1.37
  knee_pitch_1: -1.34
  ankle_pitch_1: -0.03
  ankle_yaw_1: 0.6
  hip_yaw_2: 0.5
  hip_pitch_2: 1.37
  knee_pitch_2: 1.34
  ankle_pitch_2: -0.03
  ankle_yaw_2: -0.6
  hip_yaw_3: 1.28
  hip_pitch_3: 1.29
  knee_pitch_3: 1.71
  ankle_pitch_3: 0.43
  ankle_yaw_3: -1.3
  hip_yaw_4: -1.28
  hip_pitch_4: -1.29
  knee_pitch_4: -1.71
  ankle_pitch_4: -0.43
  ankle_yaw_4: 1.3
  # the wheels (braked at their stance angle)
  j_wheel_1: 0.0
  j_wheel_2: 0.0
  j_wheel_3: 0.0
  j_wheel_4: 0.0
  # joints on no leg: held at these angles
  torso_yaw: 3.56617e-13
  velodyne_joint: 0
  d435_head_joint: 0
  j_arm1_1: 0.520149
  j_arm1_2: 0.320865
  j_arm1_3: 0.274669
  j_arm1_4: -2.23604
  j_arm1_5: 0.0500815
  j_arm1_6: -0.781461
  j_arm2_1: 0.520149
  j_arm2_2: -0.320865
  j_arm2_3: -0.274669
  j_arm2_4: -2.23604
  j_arm2_5: -0.0500815
  j_arm2_6: -0.781461
legs: {estimate: {material: aluminium-6061-t6}}
