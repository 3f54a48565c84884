# Solo-12: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# stance: the SRDF's `standing` group state (robots/solo_description/srdf/solo.srdf), copied once here
# (radians, as written there; the SRDF's root_joint pose is not used: legforce places the base).
# feet: the foot collision is a mesh (meshes/stl/with_foot/solo_foot.stl): a disc of radius 0.016 m in the
# foot's x-z plane centred at the frame origin (its vertices lie 0.00825 to 0.01612 m from the origin,
# |x|, |z| <= 0.016 m; measured by legforce from the STL). Taken as a ball of radius 0.016 m: exact
# while the terrain normal lies in the foot's x-z plane (the leg's sagittal plane).
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: solo12
description: ODRI Solo-12, 12-DOF open-source quadruped (2.5 kg) (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/solo_description/robots/solo12.urdf and robots/solo_description/srdf/solo.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/solo_description/robots/solo12.urdf
feet:
  - {name: LF, frame: FL_FOOT, radius: 0.016}
  - {name: RF, frame: FR_FOOT, radius: 0.016}
  - {name: LH, frame: HL_FOOT, radius: 0.016}
  - {name: RH, frame: HR_FOOT, radius: 0.016}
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
