# Stair-WMR linkage (seed 000) found by legforce, for the quasi-static climb of legforce/wmr/march.py.
# R, masses and mu are the baseline's (robots/stair_wmr.yaml).
#
# PROVENANCE. Not the paper's numbers (it prints none). Found on 2026-12-18 in two searches of the
# march: (1) a seeded random search (numpy default_rng(21), 300 designs drawn uniformly in bounds
# of L1..L12 and theta_max around the previous optimised design) for designs that climb one
# 150 / 260 mm step at mu 0.7; (2) a local random search around the best of those (default_rng
# 41 and 42, 800 designs, each variable times 1 + U(-0.2, 0.2)) screened on the eight single
# steps 100-137.5 mm x 220 / 300 mm at mu 0.6, then the 39 that climbed all eight evaluated on the
# 45 single steps of the robust set; this is the one with the largest smallest margin. It
# replaced the state-driven optimiser's design (tests/data/stair_wmr_state_driven.yaml), which
# the march and MuJoCo both show stalling over the first nosing.
#
# What it does (legforce wmr robust / climb / max-step / simulate, see README "stair-climbing"):
#   * single steps: all 45 of the robust set (risers 2-3 R, treads 0.22-0.30 m, mu 0.6-0.8),
#     worst margins OF1 7.58, OF2 2.10, OF4 2.53 N (state 7 does not occur); four designs within
#     0.5 % of it (and theta_max +-0.5 deg) climb all 45 too;
#   * flights of three steps in the march (with the wheel torques redistributed where the
#     seed's law would make a support pull or the linkage drop, legforce 2026-12-20): 27 of 45,
#     every 260 / 300 mm tread but three at the 150 mm riser, none of the 220 mm ones (wheel 2
#     meets the second riser with wheel 3 still on the first nosing; MuJoCo stalls there too);
#   * max-step on 260 mm treads (--steps 1, legforce 2026-12-20): at mu 0.7 every riser up to
#     201.1 mm = 4.02 R (and 206.0-213.5 mm); at mu 0.6 it fails at 56 mm (wheel 2 slips up a
#     riser this low) and climbs again from 78.5 to 196.0 mm (a gap below the robust set's
#     2 R = 100 mm);
#   * MuJoCo (wmr simulate): climbs one 150 / 260 mm step at mu 0.7 (44.8 s) and the three-step
#     flights of the 150 / 260 mm stair (mu 0.6, 95.5 s) and of the 165 / 280 mm stair (104.5 s),
#     the first of which the march climbs too (redistributed); its normal forces agree with the
#     march's drive law to 3.2 % over a whole step (see the README).
# It is NOT shown by the march to climb the robust set's flights on 220 mm treads; see the README.
kind: stair_wmr
name: stair_wmr_2026_12_18
description: 'Searched linkage: climbs every single step of the robust set (march); flights in MuJoCo.'
provenance: seeded random search of legforce's quasi-static march (see the comment at the top of
  this file); not the paper's numbers.
L1: 0.05202107512110796
L2: 0.1673139606742355
L3: 0.09387272809539947
L4: 0.33536927545954565
L5: 0.044248066867354
L6: 0.1000920523006021
L7: 0.12044985175187344
L8: 0.19961692544799572
L9: 0.002138164699230998
L10: 0.14286471170685833
L11: 0.3994127209493517
L12: 0.2134972590474143
R: 0.05
theta_max: 77.5281360004256
M_b: 6.0
M_W1: 0.8
M_W2: 0.8
mu: 0.7
