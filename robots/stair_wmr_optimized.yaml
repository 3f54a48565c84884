# Stair-WMR linkage (seed 000) found by legforce, for the quasi-static climb of legforce/wmr/march.py.
# R, masses and mu are the baseline's (robots/stair_wmr.yaml).
#
# PROVENANCE. Not the paper's numbers (it prints none). Found on 2026-12-18 by a seeded random
# search (numpy default_rng(21), 300 designs drawn uniformly in L1..L12 and theta_max bounds
# around the previous optimised design) for designs that climb one 150 / 260 mm step at mu 0.7 in
# the march; of the six found, this one climbs the most stairs of the robust set. It replaced the
# previous file (three runs of `legforce wmr optimize` with the state-driven climb), which the
# march and MuJoCo both show stalling with wheel 1 over the first nosing and the pin at its stop
# (eq. 23's theta_max), and which climbs none of the robust set.
#
# What it does (legforce wmr robust / climb / max-step / simulate, see README "stair-climbing"):
#   * single steps (--flight-steps 1): 33 of the 45 stairs of the robust set (risers 2-3 R,
#     treads 0.22-0.30 m, mu 0.6-0.8): every stair at mu 0.7 and 0.8 and the 150 mm risers at
#     mu 0.6; at mu 0.6 the 100-137.5 mm risers fail (wheel 2 slips up the riser in state 3-2);
#   * flights of three steps: 2 of 45 (the 100 mm risers on 260 and 300 mm treads at mu 0.7);
#     on the others wheel 1 meets the next riser while wheel 2 is still on the nosing below
#     (its wheelbase, 0.41 m, exceeds the treads) and the robot jams;
#   * max-step on 260 mm treads at mu 0.7: every riser up to 182.6 mm = 3.65 R;
#   * MuJoCo (wmr simulate): climbs one 150 / 260 mm step at mu 0.7, and three-step flights of
#     the 150 / 260 mm stair (mu 0.6, 94.7 s) and of the 165 / 280 mm stair (101.3 s), where the
#     quasi-static march jams: the march is conservative against the dynamic model.
# It is NOT a design that climbs the whole robust set; none was found (see the README).
kind: stair_wmr
name: stair_wmr_optimized
description: 'Searched linkage: climbs single 100-150 mm steps at mu >= 0.7 (march), flights in MuJoCo.'
provenance: seeded random search of legforce's quasi-static march (see the comment at the top of
  this file); not the paper's numbers.
L1: 0.04493423970234403
L2: 0.18371587216254193
L3: 0.08827823857730842
L4: 0.401550644373686
L5: 0.0447142719229371
L6: 0.11285191080014798
L7: 0.1459811858206903
L8: 0.24905722445923834
L9: 0.002299346975651456
L10: 0.13792529812957777
L11: 0.40669577228411324
L12: 0.2318838590652159
R: 0.05
theta_max: 64.79685009590128
M_b: 6.0
M_W1: 0.8
M_W2: 0.8
mu: 0.7
