# The planar leg mechanism of seed 001, section 8: link 1 (AB) from the hip A, link 2 (BC),
# foot 3 pinned at C whose circular sole rolls on the ground at P, over one stance phase.
# Conventions: SI units; x forward (walking direction), y up; angles absolute from +x, CCW
# positive [rad]; the hip path is measured from the ground's base line (the slope, or the
# tread's height on stairs) and shifted along x so that the first contact lies at the sole
# parameter foot.start on the terrain's reference point.
kind: leg_mechanism
name: leg_mechanism
description: >
  Planar leg of a small walking robot (seed 001 sect. 8): 0.22 m thigh AB, 0.22 m shank BC, a
  foot with a 0.12 m radius sole; one 0.5 s stance phase with the hip moving 0.15 m forward,
  carrying a third of a 15 kg robot's weight (hip load 49.05 N), driven at the hip and knee.
provenance: >
  Seed 001 gives no masses, lengths, inertias, drive law or sole dimensions (seed-math 2.7, 2.9).
  Every number here is a plausible value chosen by legforce for a ~0.45 m leg of a robot of
  about 15 kg (this leg's links about 1.5 kg in all); none is the paper's.
gravity: 9.81
mu: 0.6                       # rubber sole on concrete (plausible value, not the paper's)
hip:                          # motion of the hip point A [m], expressions of t [s]
  x: "0.3*t"                  # X_A(t): 0.3 m/s forward
  y: "0.40 + 0.005*sin(2*pi*t/0.5)"   # Y_A(t): 0.40 m above the base line, 5 mm bob
hip_load:                     # the body's share carried by this leg, pressing down on the hip A
  # Chosen (the seed gives none): a 15 kg robot on 3 supporting legs (a hexapod's tripod),
  # shared evenly: 15 kg x 9.81 m/s^2 / 3 = 49.05 N. The hip's force on AB then has the known
  # vertical component R01_y = -49.05 N; its horizontal component stays unknown (the body and
  # the other legs supply it), so two joints are driven.
  vertical_N: 49.05
drive:
  phi1: "-1.22 - 0.9*t + 0.3*t**2"    # phi1(t) [rad]: the thigh swings back
  # Driven: the hip (M01 at A) and the knee (M12 at B); the ankle C is a passive pin (no
  # moment), the common arrangement of a walking leg with a rolling foot. Drives at A and C
  # (a passive knee) would make the shank nearly a two-force member inclined about 30 degrees
  # from the ground at the end of the stance: the shipped sole would slip by 16-52 N.
  joints: [A, B]
  limits_deg: [-150, -30]     # joint limits of phi1 [deg]
step:
  duration: 0.5               # [s] the stance phase analysed
  instants: 101
AB:                           # thigh
  length: 0.22                # [m]
  mass: 0.7                   # [kg]
  com: [0.10, 0.0]            # (x_1G1, y_1G1) in link coordinates [m]
  inertia: 0.0035             # I_G1 [kg m^2] (~ m L^2 / 12 of a 0.22 m bar)
BC:                           # shank
  length: 0.22
  mass: 0.5
  com: [0.11, 0.0]
  inertia: 0.0025
foot:
  mass: 0.3                   # [kg]
  com: [0.02, -0.02]          # (x_3G3, y_3G3) in the foot frame (origin C, x3 forward) [m]
  inertia: 0.0004             # I_G3 [kg m^2]
  sole:
    family: circular
    radius: 0.12              # [m]
    pin_height: 0.05          # C above the sole's lowest point [m]
    heel: 0.05                # arc length behind the lowest point [m]
    toe: 0.12                 # arc length ahead of it [m]
  start: -0.02                # lam of the first contact (20 mm behind the lowest point)
sole_design:                  # leg sole-design: the family varied within these bounds
  family: circular
  bounds:
    radius: [0.06, 0.40]
    pin_height: [0.03, 0.08]
  terrains: [flat, slope-10deg, stairs]
  candidates: 12
# The gravity-compensation cam (seed 001 sect. 8, seed-math 2.8; legforce leg cam). Its link
# numbers are those of the seed's cam figure: link 3 turns about the pin B of link 2, which carries
# the cam; the follower 8 slides along link 3 with its roller 9, the spring 7 pulls the follower's
# pin F towards H on link 2. Its masses and distances are the cam mechanism's own (chosen, see
# docs/leg_cam.md), not derived from the links above.
cam:
  # Chosen values, not the paper's (seed 001 gives no cam dimensions).
  masses: {m3: 1.2, m4: 0.1, m7: 0.08, m8: 0.25, m9: 0.05}   # kg: link 3, pin F part,
                                                            # spring, follower, roller
  BG3: 0.12            # m, B to link 3's centre of mass, along link 3
  DF: 0.03             # m, roller centre D to the spring pin F, along link 3
  DG8: 0.02            # m, D to the follower's centre of mass, along link 3
  H: [0.0, 0.10]       # m, spring anchor on link 2 (link-2 frame: origin B, x horizontal, y up)
  roller_radius: 0.008 # m
  phi3_range_deg: [-30, 40]
  BD_initial: 0.06     # m, BD at the start of the range
  force_law: {kind: linear, stiffness: 180.0, preload: 33.0}  # N/m; N at the start
  stroke: [0.03, 0.09] # m, BD limits of the follower's slide
  pressure_angle_max_deg: 30
  samples: 141
