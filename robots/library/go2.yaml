# Go2: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: the SRDF's `standing` group state (robots/go2_description/srdf/go2.srdf), copied once here
# (radians, as written there; the SRDF's root_joint pose is not used: legforce places the base).
# feet: the foot collision is a mesh (collisions/foot_convex.stl), not a sphere (its vertices lie 0.019 to
# 0.026 m from the frame origin, off-centre by 3.5 mm): no radius given, the frame origin is the contact point.
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: go2
description: Unitree Go2, 12-DOF quadruped (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/go2_description/urdf/go2.urdf and robots/go2_description/srdf/go2.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/go2_description/urdf/go2.urdf
feet:
  - {name: LF, frame: FL_foot}
  - {name: RF, frame: FR_foot}
  - {name: LH, frame: RL_foot}
  - {name: RH, frame: RR_foot}
stance:  # radians, from the SRDF `standing` state
  FL_hip_joint: 0.068
  FL_thigh_joint: 0.785
  FL_calf_joint: -1.44
  FR_hip_joint: -0.068
  FR_thigh_joint: 0.785
  FR_calf_joint: -1.44
  RL_hip_joint: 0.068
  RL_thigh_joint: 0.785
  RL_calf_joint: -1.44
  RR_hip_joint: -0.068
  RR_thigh_joint: 0.785
  RR_calf_joint: -1.44
legs: {estimate: {material: aluminium-6061-t6}}
