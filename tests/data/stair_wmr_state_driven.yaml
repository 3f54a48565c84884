# TEST FIXTURE, not a shipped design: robots/stair_wmr_optimized.yaml as shipped until 2026-12-18
# (the compromise of three runs of the state-driven optimiser, header below). The presupposed-state
# tests (wmr forces: states 3-1, 4, 7) and the march and MuJoCo tests keep using it because its
# states are known; the march shows it stalling over the first nosing (see the README).
# Optimised stair-WMR linkage (seed 000), found by legforce's multi-objective optimisation of
# L1..L12 for the 150 mm / 260 mm test stair; R, masses and mu are the baseline's
# (robots/stair_wmr.yaml) and theta_max follows from eq. (23) for the 150 mm riser.
#
# PROVENANCE. Not the paper's numbers (it prints none). Found in three stages on 2026-12-13:
#   1. legforce wmr optimize stair_wmr --stair stairs -o opt2 --weights 4 --population 10
#      --generations 8 --seed 1   (480 designs, 127 s on 2 cores, with an earlier evaluator);
#      its Pareto design with the largest smallest margin became the base of
#   2. legforce wmr optimize BASE.yaml --stair stairs -o opt5 --weights 5 --population 12
#      --generations 10 --spread 0.12 --seed 5   (780 designs, 218 s); its compromise was this
#      file at commit f7b5e22. That design turned out to slide back in state 3-1 (margin -0.004 N)
#      once state 3-1 was modelled, so it became the base of
#   3. legforce wmr optimize robots/stair_wmr_optimized.yaml (at commit f7b5e22) --stair stairs
#      -o opt7 --weights 5 --population 12 --generations 10 --spread 0.12 --seed 6
#      (781 designs, 455 s on 2 cores while other jobs ran; OF2 includes state 3-1, and the
#      compromise is chosen among the designs whose four margins are >= 0). This file is that
#      compromise, full precision.
# The run reported OF1..OF4 = 9.93, 2.33, 15.80, 43.81 N. Since then the climb's domain check
# keeps wheel contacts off the nosing arcs and places each state's domain ends between grid
# points; with that, tests/test_wmr_climb.py verifies: the whole climb of the 150 mm riser (3 R)
# succeeds with OF1..OF4 = 9.93, 2.33, 16.27, 41.82 N, and legforce wmr max-step gives 3.00 R.
kind: stair_wmr
name: stair_wmr_state_driven
description: 'Optimised linkage: climbs the 150 mm test riser (3 wheel radii).'
provenance: legforce wmr optimize, three stages (see the comment at the top of this
  file); not the paper's numbers.
L1: 0.10301302635861218
L2: 0.26465088817188803
L3: 0.0820739679044293
L4: 0.20112606722110082
L5: 0.027570634576624436
L6: 0.10938168472387068
L7: 0.19766790201177423
L8: 0.0771193133884767
L9: 0.002243515528105303
L10: 0.05318429118786356
L11: 0.4102006696824286
L12: 0.1715074036854772
R: 0.05
theta_max: 23.38119452398591
M_b: 6.0
M_W1: 0.8
M_W2: 0.8
mu: 0.7
