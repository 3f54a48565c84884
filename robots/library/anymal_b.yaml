# ANYmal B: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: the SRDF's `standing` group state (robots/anymal_b_simple_description/srdf/anymal.srdf), copied once here
# (radians, as written there; the SRDF's root_joint pose is not used: legforce places the base).
# feet: the *_FOOT collision (robots/anymal.urdf) is a sphere of radius 0.031 m centred 0.02325 m above the frame origin along the foot frame's z: its lowest point is 0.00775 m below the origin (offset along -n; exact when the foot frame's z is the terrain normal).
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: anymal_b
description: ANYbotics ANYmal B (simple description), 12-DOF quadruped (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/anymal_b_simple_description/robots/anymal.urdf and robots/anymal_b_simple_description/srdf/anymal.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/anymal_b_simple_description/robots/anymal.urdf
feet:
  - {name: LF, frame: LF_FOOT, offset: 0.00775}
  - {name: RF, frame: RF_FOOT, offset: 0.00775}
  - {name: LH, frame: LH_FOOT, offset: 0.00775}
  - {name: RH, frame: RH_FOOT, offset: 0.00775}
stance:  # radians, from the SRDF `standing` state
  LF_HAA: -0.1
  LF_HFE: 0.7
  LF_KFE: -1
  RF_HAA: 0.1
  RF_HFE: 0.7
  RF_KFE: -1
  LH_HAA: -0.1
  LH_HFE: -0.7
  LH_KFE: 1
  RH_HAA: 0.1
  RH_HFE: -0.7
  RH_KFE: 1
legs: {estimate: {material: aluminium-6061-t6}}
