"""The leg mechanism of seed 001, section 8 (seed-math 2.7-2.9): kinematics with a rolling sole,
kinetostatics with inertia, slip and tipping, sole design, and the gravity-compensation cam
(:mod:`legforce.leg.cam`)."""
