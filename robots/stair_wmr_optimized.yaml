# Optimised stair-WMR linkage (seed 000), found by legforce's multi-objective optimisation of
# L1..L12 for the 150 mm / 260 mm test stair; R, masses and mu are the baseline's
# (robots/stair_wmr.yaml) and theta_max follows from eq. (23) for the 150 mm riser.
#
# PROVENANCE. Not the paper's numbers (it prints none). Found in two stages on 2026-12-13:
#   1. legforce wmr optimize stair_wmr --stair stairs -o opt2 --weights 4 --population 10
#      --generations 8 --seed 1   (480 designs, 127 s on 2 cores, with an earlier evaluator that
#      did not yet treat lift-off as a constraint); its Pareto design with the largest smallest
#      margin became the base of
#   2. legforce wmr optimize BASE.yaml --stair stairs -o opt5 --weights 5 --population 12
#      --generations 10 --spread 0.12 --seed 5   (780 designs, 218 s on 2 cores); this file is its
#      compromise design, full precision (the climb is sensitive: OF2 is only 0.8 N).
# Verified by tests/test_wmr_climb.py: the whole climb of the 150 mm riser (3 R) succeeds and
# legforce wmr max-step gives 3.00 R.
kind: stair_wmr
name: stair_wmr_optimized
description: 'Optimised linkage: climbs the 150 mm test riser (3 wheel radii).'
provenance: legforce wmr optimize, two stages (see the comment at the top of this
  file); not the paper's numbers.
L1: 0.09875646737291277
L2: 0.24360970290794678
L3: 0.07513243882105564
L4: 0.1826800822020766
L5: 0.02607271766889209
L6: 0.11383872241893506
L7: 0.18762718973318696
L8: 0.07167170845519284
L9: 0.002038038549395009
L10: 0.05708325581248061
L11: 0.4057365709528358
L12: 0.17918512603970743
R: 0.05
theta_max: 21.12357054486837
M_b: 6.0
M_W1: 0.8
M_W2: 0.8
mu: 0.7
