# HyQ: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: the SRDF's `standing` group state (robots/hyq_description/srdf/hyq.srdf), copied once here
# (radians, as written there; the SRDF's root_joint pose is not used: legforce places the base).
# feet: the *_foot collision is a sphere of radius 0.02175 m centred at the frame origin.
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: hyq
description: IIT HyQ, 12-DOF hydraulic quadruped (no sensors) (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/hyq_description/robots/hyq_no_sensors.urdf and robots/hyq_description/srdf/hyq.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/hyq_description/robots/hyq_no_sensors.urdf
feet:
  - {name: LF, frame: lf_foot, radius: 0.02175}
  - {name: RF, frame: rf_foot, radius: 0.02175}
  - {name: LH, frame: lh_foot, radius: 0.02175}
  - {name: RH, frame: rh_foot, radius: 0.02175}
stance:  # radians, from the SRDF `standing` state
  lf_haa_joint: -0.2
  lf_hfe_joint: 0.75
  lf_kfe_joint: -1.5
  lh_haa_joint: -0.2
  lh_hfe_joint: -0.75
  lh_kfe_joint: 1.5
  rf_haa_joint: -0.2
  rf_hfe_joint: 0.75
  rf_kfe_joint: -1.5
  rh_haa_joint: -0.2
  rh_hfe_joint: -0.75
  rh_kfe_joint: 1.5
legs: {estimate: {material: aluminium-6061-t6}}
