# Stair-WMR linkage (seed 000) found by legforce, for the quasi-static climb of legforce/wmr/march.py.
# R, masses and mu are the baseline's (robots/stair_wmr.yaml).
#
# PROVENANCE. Not the paper's numbers (it prints none). Found on 2026-12-20 by seeded searches of
# the march with MuJoCo in the loop; the last stage is tools/search_stair_wmr.py (--seed 3), the
# first two were one-off scripts, described here:
# (1) a random search (numpy default_rng(11)) around the previous shipped design, each length
# times U(0.8, 1.2), theta_max U(60, 85) deg, wheels 2 and 3 at most 0.17 m apart on the floor,
# screened on the robust set's 15 three-step flights on 220 mm treads; (2) perturbations of its
# best (default_rng(1), lengths times 1 + U(-s, s), s in 0.02-0.1) kept when the march climbs all
# 15 of those flights and all 45 single steps, then simulated in MuJoCo (wmr simulate's model)
# up the 3-step flights 165 / 280 mm and 150 / 260 mm at mu 0.6 and 150 / 220 mm at mu 0.7;
# (3) a hill-climb (default_rng(3), s in 0.01-0.08) on the number of the 45 flights climbed,
# every step kept only if MuJoCo climbs the three flights: 40 -> 45 flights in 50 designs.
# It replaced the design of 2026-12-18 (kept as tests/data/stair_wmr_2026_12_18.yaml), which
# the march showed climbing 29 of the 45 flights and none on 220 mm treads.
#
# What it does (legforce wmr robust / climb / max-step / simulate, see README "stair-climbing"):
#   * the march: all 45 single steps and all 45 three-step flights of the robust set (risers
#     2-3 R, treads 0.22-0.30 m, mu 0.6-0.8); eight designs within 0.5 % of its lengths and
#     0.5 deg of its theta_max (seeded, default_rng(5)) climb all 90 too;
#   * MuJoCo (wmr simulate): climbs the three 3-step flights above (see the README for times);
#     at the soft tyre's contact (0.1 s). Over the contact range (wmr robust --confirm,
#     2026-12-25) two of the robust set's five corner flights stall at the stiff 0.02 s contact;
#   * theta_max 84.65 deg is near the search's bound of 85 deg: eq. (23)'s value for one riser
#     is a bound, not a target (a larger theta_max lets link 1 fold further before the stop).
kind: stair_wmr
name: stair_wmr_optimized
description: 'Searched linkage: climbs every step and three-step flight of the robust set (march) and the test flights in MuJoCo.'
provenance: seeded random search of legforce's quasi-static march (see the comment at the top of
  this file); not the paper's numbers.
L1: 0.05640000764301364
L2: 0.14367120717875972
L3: 0.0859260056405604
L4: 0.28527265989224393
L5: 0.038528252711188905
L6: 0.10340148441272522
L7: 0.10690764656995703
L8: 0.19308241539410384
L9: 0.0017643120338602936
L10: 0.14950372138433488
L11: 0.367004274932154
L12: 0.21406086046335582
R: 0.05
theta_max: 84.6548165999148
M_b: 6.0
M_W1: 0.8
M_W2: 0.8
mu: 0.7
# how the wheel motors are commanded, which every climb verdict assumes (docs/wmr.md, Drive):
# torque = a force-distribution controller sets each wheel's torque. Seed 000's robot has
# speed-controlled in-wheel motors; the speed models that let several wheels roll at once
# (--friction-law servo | tyre) still drop on most flights (issue 26), so the shipped verdicts
# are the torque drive's, and say so.
drive: torque
