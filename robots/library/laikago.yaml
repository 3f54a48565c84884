# Laikago: a library robot (pip install legforce[robots]). The URDF and its meshes are those of
# the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: example-robot-data ships no SRDF for Laikago (robots/laikago_description has only
# urdf/ and meshes/), so there is no `standing` state to copy. The stance below is legforce's
# choice, a plausible crouch in the style of the other Unitree robots' SRDFs (hip 0, thigh
# 0.8 rad, calf -1.6 rad, as in b1.srdf), well inside the URDF's joint limits (thigh -0.52 to
# 3.93 rad, calf -2.78 to -0.61 rad); it is not Unitree's nor the package's.
# feet: the *_foot collision (urdf/laikago.urdf) is a sphere of radius 0.0265 m centred at the frame origin.
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: laikago
description: Unitree Laikago, 12-DOF quadruped (example-robot-data; stance chosen by legforce; sections estimated)
provenance: URDF from example-robot-data robots/laikago_description/urdf/laikago.urdf (no SRDF shipped; stance chosen by legforce); foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/laikago_description/urdf/laikago.urdf
feet:
  - {name: LF, frame: FL_foot, radius: 0.0265}
  - {name: RF, frame: FR_foot, radius: 0.0265}
  - {name: LH, frame: RL_foot, radius: 0.0265}
  - {name: RH, frame: RR_foot, radius: 0.0265}
stance:  # radians, chosen by legforce (no SRDF shipped)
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
