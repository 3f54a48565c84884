# B1: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: the SRDF's `standing` group state (robots/b1_description/srdf/b1.srdf), copied once here
# (radians, as written there; the SRDF's root_joint pose is not used: legforce places the base).
# feet: the *_foot collision (urdf/b1.urdf) is a sphere of radius 0.04 m centred at the frame origin.
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: b1
description: Unitree B1, 12-DOF quadruped (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/b1_description/urdf/b1.urdf and robots/b1_description/srdf/b1.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/b1_description/urdf/b1.urdf
feet:
  - {name: LF, frame: FL_foot, radius: 0.04}
  - {name: RF, frame: FR_foot, radius: 0.04}
  - {name: LH, frame: RL_foot, radius: 0.04}
  - {name: RH, frame: RR_foot, radius: 0.04}
stance:  # radians, from the SRDF `standing` state
  FL_calf_joint: -1.6
  FL_hip_joint: 0
  FL_thigh_joint: 0.8
  FR_calf_joint: -1.6
  FR_hip_joint: 0
  FR_thigh_joint: 0.8
  RL_calf_joint: -1.6
  RL_hip_joint: 0
  RL_thigh_joint: 0.8
  RR_calf_joint: -1.6
  RR_hip_joint: 0
  RR_thigh_joint: 0.8
legs: {estimate: {material: aluminium-6061-t6}}
