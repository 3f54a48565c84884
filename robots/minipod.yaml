# minipod: any-URDF robot example. The URDF beside this file describes the kinematics and mass
# properties; this sidecar names the feet and (optionally) the leg beam sections.
# All numbers are chosen by legforce as plausible values for a 3 kg robot with aluminium tube
# legs (D 12 mm x 1 mm: E 70 GPa, G 26 GPa); none comes from the seeds.
kind: urdf
name: minipod
description: Small 3-DOF-per-leg quadruped from a hand-written URDF (any-URDF example).
provenance: Numbers chosen by legforce (plausible small robot); the seeds give none.
urdf: minipod.urdf
foot_mu: 0.7
feet:
  - {name: FL, frame: FL_foot}
  - {name: FR, frame: FR_foot}
  - {name: HL, frame: HL_foot}
  - {name: HR, frame: HR_foot}
stance:                       # radians; joints not named stay at 0
  FL_hip: 0.6
  FL_knee: -1.2
  FR_hip: 0.6
  FR_knee: -1.2
  HL_hip: 0.6
  HL_knee: -1.2
  HR_hip: 0.6
  HR_knee: -1.2
legs:
  - foot: FL
    segments: &tube_leg        # abduction offset, thigh, shank
      - {EI_y: 400, EI_z: 400, GI_x: 300}
      - &tube {E: 7.0e10, G: 2.6e10, I_y: 5.18e-10, I_z: 5.18e-10, J: 1.036e-9, A: 3.456e-5}
      - *tube
  - {foot: FR, segments: *tube_leg}
  - {foot: HL, segments: *tube_leg}
  - {foot: HR, segments: *tube_leg}
