# The passive-linkage stair-climbing wheeled robot of seed 000 (Woo, Choi, Kim, Kim, Kwak;
# KAIST/KIST), one side of the linkage. Design variables under the paper's names (its Fig. 4);
# their meaning is that of seed-math 1.2 (positions in the rest pose, x from the wheel-3 axle C,
# all axles at height R on a flat floor):
#   C (0, R)  B (L11 - L12, R)  A (L11, R)  P (L11 - L6, R - L5)  Q (L4, L3)  R (L8, L7)
#   S (L10, R - L9)  G (L2, L1)
# PROVENANCE. The paper prints NO values for any of these. This baseline is chosen by legforce as
# a plausible design for the seed's test stair (riser 150 mm, tread 260 mm, our reading of the
# text's swapped numbers), with a wheel radius of 50 mm so that three wheel radii (the paper's
# reported capability) equal the riser height. Masses and mu are plausible values (aluminium
# linkage, geared in-wheel motors, rubber tyres), not the paper's.
kind: stair_wmr
name: stair_wmr
description: Seed-000 stair-climbing WMR, baseline design chosen by legforce (R = 50 mm).
provenance: All numbers chosen by legforce (plausible baseline); the seed gives no values.
L1: 0.150      # [m] height of the body's centre of gravity G
L2: 0.200      # [m] G ahead of C
L3: 0.120      # [m] height of Q (link 1 - link 2)
L4: 0.160      # [m] Q ahead of C
L5: 0.030      # [m] P below the axle line (the limited pin sits below the wheel axes)
L6: 0.090      # [m] P behind the wheel-1 axle A
L7: 0.200      # [m] height of R (link 2 - link 3)
L8: 0.080      # [m] R ahead of C
L9: 0.000      # [m] S below the axle line (0: on it)
L10: 0.080     # [m] S ahead of C (link 3 vertical in the rest pose)
L11: 0.400     # [m] wheelbase A - C
L12: 0.180     # [m] wheelbase A - B
R: 0.050       # [m] wheel radius
theta_max: 35  # [deg] limit of theta1 - theta_b at the pin P
M_b: 6.0       # [kg] body (each side's linkage carries M_b / 2)
M_W1: 0.8      # [kg] wheel 1 and wheel 2, each (with in-wheel motor and harmonic gear)
M_W2: 0.8      # [kg] wheel 3
mu: 0.7        # [-] dynamic Coulomb coefficient, rubber on wood or concrete
# how the wheel motors are commanded, which every climb verdict assumes (docs/wmr.md, Drive):
# torque = a force-distribution controller sets each wheel's torque. Seed 000's robot has
# speed-controlled in-wheel motors; the speed models that let several wheels roll at once
# (--friction-law servo | tyre) still drop on most flights (issue 26), so the shipped verdicts
# are the torque drive's, and say so.
drive: torque
