# Solo-8: a library robot (pip install legforce[robots]). The URDF, its meshes and the SRDF
# are those of the example-robot-data package (BSD-3-Clause), found in the installed package.
# Solo-8 has 2 joints per leg (HFE, KFE: both about the body's y axis), so each leg moves in its
# sagittal plane only: its joints cannot resist a lateral (y) foot force; the base's lateral
# equilibrium rests on the contacts, and the methods that need a leg's joints to carry every
# direction say so (see the README's robot library section).
# stance: the SRDF's `standing` group state (robots/solo_description/srdf/solo.srdf, shared with
# Solo-12; its *_HAA entries name joints Solo-8 does not have and are left out, as Pinocchio's
# loadReferenceConfigurations does), copied once here (radians, as written there; the SRDF's
# root_joint pose is not used: legforce places the base).
# feet: the foot collision is a mesh (meshes/obj/with_foot/solo_foot.obj, the same foot as
# Solo-12): a disc of radius 0.016 m in the foot's x-z plane centred at the frame origin (its
# vertices lie 0.0017 to 0.0161 m from the origin, |x|, |z| <= 0.016 m, |y| <= 0.00825 m;
# measured by legforce from the OBJ). Taken as a ball of radius 0.016 m: exact while the terrain
# normal lies in the foot's x-z plane (the leg's sagittal plane).
# legs: sections estimated from the URDF links as aluminium 6061-T6 tubes (legforce's choice of
# material: the URDF gives no sections), so the flexibility forces are estimates.
kind: urdf
name: solo8
description: ODRI Solo-8, 8-DOF open-source quadruped, 2 joints per leg (example-robot-data; sections estimated)
provenance: URDF and standing pose from example-robot-data robots/solo_description/robots/solo.urdf and robots/solo_description/srdf/solo.srdf; foot geometry from the URDF's foot collision; sections estimated (legforce)
data_package: example-robot-data
urdf: package://example-robot-data/robots/solo_description/robots/solo.urdf
feet:
  - {name: LF, frame: FL_FOOT, radius: 0.016}
  - {name: RF, frame: FR_FOOT, radius: 0.016}
  - {name: LH, frame: HL_FOOT, radius: 0.016}
  - {name: RH, frame: HR_FOOT, radius: 0.016}
stance:  # radians, from the SRDF `standing` state (its *_HAA entries left out)
  FL_HFE: 0.8
  FL_KFE: -1.6
  HL_HFE: -0.8
  HL_KFE: 1.6
  FR_HFE: 0.8
  FR_KFE: -1.6
  HR_HFE: -0.8
  HR_KFE: 1.6
legs: {estimate: {material: aluminium-6061-t6}}
