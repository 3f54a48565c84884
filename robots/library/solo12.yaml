# Solo-12: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: the SRDF's `standing` group state (robots/solo_description/srdf/solo.srdf), copied once here
# (radians, as written there; the SRDF's root_joint pose is not used: legforce places the base).
# feet: the foot collision is a mesh (solo_foot.stl), not a sphere: no radius given; the frame origin is the contact point.
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: solo12
description: ODRI Solo-12, 12-DOF open-source quadruped (2.5 kg) (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/solo_description/robots/solo12.urdf and robots/solo_description/srdf/solo.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/solo_description/robots/solo12.urdf
feet:
  - {name: LF, frame: FL_FOOT}
  - {name: RF, frame: FR_FOOT}
  - {name: LH, frame: HL_FOOT}
  - {name: RH, frame: HR_FOOT}
stance:  # radians, from the SRDF `standing` state
  FL_HAA: 0.1
  FL_HFE: 0.8
  FL_KFE: -1.6
  HL_HAA: 0.1
  HL_HFE: -0.8
  HL_KFE: 1.6
  FR_HAA: -0.1
  FR_HFE: 0.8
  FR_KFE: -1.6
  HR_HAA: -0.1
  HR_HFE: -0.8
  HR_KFE: 1.6
legs: {estimate: {material: aluminium-6061-t6}}
