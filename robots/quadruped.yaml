# Modular quadruped: 2 modules x 2 legs x 3 revolute joints (seed 001, "Modular Walking
# Robots", Ion, Simionescu, Curaj et al.).
#
# PROVENANCE OF THE NUMBERS. The seed gives the structure (modules, 3-DOF legs, DH chains,
# 3 inter-module joints theta7..theta12, upper/middle/lower leg elements with GI_x, EI_y, EI_z)
# but NO masses, lengths or stiffnesses. Every number below is chosen by legforce as a plausible
# value for a small aluminium walking robot of this layout; none is the paper's:
#   * platform 0.30 x 0.20 x 0.08 m aluminium box, 3.0 kg per module; box inertia m(b^2+c^2)/12;
#   * module pitch 0.35 m (0.175 m from each platform centre to the inter-module joint block);
#   * legs: coxa 0.05 m, femur 0.15 m, tibia 0.20 m (proportions of common 3-DOF hexapods);
#   * link masses 0.15 / 0.30 / 0.25 kg, slender-rod inertias m L^2 / 12;
#   * sections: coxa a stiff aluminium block (EI 800 N m^2, GI_x 600 N m^2 given directly);
#     femur an aluminium tube D 20 mm x 2 mm (E 70 GPa, G 26 GPa, I = pi (D^4 - d^4) / 64,
#     J = 2 I, A = pi (D^2 - d^2) / 4); tibia an aluminium tube D 16 mm x 1.5 mm; both given
#     as direct sections (these rounded values, the outer radius as the extreme fibre) of an
#     inline 6061-T6 with the rounded moduli, so that stresses and safety factors follow
#     (allowable = the 276 MPa tensile yield of the ASM data sheet);
#   * foot friction 0.8 (rubber foot pad).
#
# Frames: platform x forward, y left, z up. DH convention A = Rz(theta) Tz(d) Tx(a) Rx(alpha),
# theta = q + theta_offset. Leg DH frame 0 has z vertical at the hip; the foot is the origin of
# DH frame 3 (the tibia tip). Segment mass properties are in their DH frame j (x along the link,
# from O_(j-1) to O_j, so the centre of mass of a uniform link is at x = -a/2).
kind: modular
name: quadruped
description: Two-module quadruped (seed 001), 12 leg joints, 3 inter-module joints.
provenance: All numbers chosen by legforce (plausible small aluminium robot); the seed gives none.
angle_unit: deg
foot_mu: 0.8

modules:
  - &module
    name: M1
    platform: {mass: 3.0, com: [0, 0, 0], inertia: [0.0116, 0.0241, 0.0325]}
    size: [0.30, 0.20, 0.08]
  - {<<: *module, name: M2}

inter_module:
  - &link
    parent: M1
    child: M2
    mount: {xyz: [-0.175, 0, 0], rpy: [0, 0, 0]}     # from platform centre to the joint block
    joints:                                          # yaw (theta7), pitch (theta8), roll (theta9)
      - {name: theta7, a: 0, alpha: -90, d: 0, theta_offset: 0, limits: [-30, 30]}
      - {name: theta8, a: 0, alpha: 90, d: 0, theta_offset: 90, limits: [-30, 30]}
      - {name: theta9, a: 0, alpha: 0, d: 0, theta_offset: 0, limits: [-20, 20]}
    child_mount: {xyz: [0, 0, -0.175], rpy: [0, -90, 0]}   # DH frame 9 -> platform of M2

legs:
  - &left_leg
    name: LF
    module: M1
    mount: {xyz: [0, 0.10, 0], rpy: [0, 0, 90]}       # hip on the left side, DH x0 pointing out
    joints:
      - {name: LF_hip, a: 0.05, alpha: 90, d: 0, theta_offset: 0, limits: [-45, 45], effort: 8}
      - {name: LF_knee, a: 0.15, alpha: 0, d: 0, theta_offset: 0, limits: [-60, 90], effort: 8}
      - {name: LF_ankle, a: 0.20, alpha: 0, d: 0, theta_offset: 0, limits: [-150, 0], effort: 8}
    foot: [0, 0, 0]
    stance: [0, 25, -105]
    segments: &segments
      - {name: upper, mass: 0.15, com: [-0.025, 0, 0], inertia: [7.5e-6, 3.1e-5, 3.1e-5],
         EI_y: 800, EI_z: 800, GI_x: 600}
      - {name: middle, mass: 0.30, com: [-0.075, 0, 0], inertia: [3.0e-5, 5.6e-4, 5.6e-4],
         section: {shape: direct, A: 1.131e-4, I_y: 4.637e-9, I_z: 4.637e-9, J: 9.274e-9,
                   c_y: 0.010, c_z: 0.010},
         material: &aluminium {E: 7.0e10, G: 2.6e10, density: 2700, allowable: 2.76e8,
                               source: "6061-T6 yield 276 MPa, 2.70 g/cm^3 (ASM); E, G rounded"}}
      - {name: lower, mass: 0.25, com: [-0.10, 0, 0], inertia: [1.6e-5, 8.3e-4, 8.3e-4],
         section: {shape: direct, A: 6.833e-5, I_y: 1.815e-9, I_z: 1.815e-9, J: 3.630e-9,
                   c_y: 0.008, c_z: 0.008}, material: *aluminium}
  - &right_leg
    <<: *left_leg
    name: RF
    mount: {xyz: [0, -0.10, 0], rpy: [0, 0, -90]}     # mirrored by a half turn about z
    joints:
      - {name: RF_hip, a: 0.05, alpha: 90, d: 0, theta_offset: 0, limits: [-45, 45], effort: 8}
      - {name: RF_knee, a: 0.15, alpha: 0, d: 0, theta_offset: 0, limits: [-60, 90], effort: 8}
      - {name: RF_ankle, a: 0.20, alpha: 0, d: 0, theta_offset: 0, limits: [-150, 0], effort: 8}
  - <<: *left_leg
    name: LH
    module: M2
    joints:
      - {name: LH_hip, a: 0.05, alpha: 90, d: 0, theta_offset: 0, limits: [-45, 45], effort: 8}
      - {name: LH_knee, a: 0.15, alpha: 0, d: 0, theta_offset: 0, limits: [-60, 90], effort: 8}
      - {name: LH_ankle, a: 0.20, alpha: 0, d: 0, theta_offset: 0, limits: [-150, 0], effort: 8}
  - <<: *right_leg
    name: RH
    module: M2
    joints:
      - {name: RH_hip, a: 0.05, alpha: 90, d: 0, theta_offset: 0, limits: [-45, 45], effort: 8}
      - {name: RH_knee, a: 0.15, alpha: 0, d: 0, theta_offset: 0, limits: [-60, 90], effort: 8}
      - {name: RH_ankle, a: 0.20, alpha: 0, d: 0, theta_offset: 0, limits: [-150, 0], effort: 8}
