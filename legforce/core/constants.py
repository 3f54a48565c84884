"""Physical constants and every numerical tolerance of legforce, in one place."""

from __future__ import annotations

import numpy as np

#: Standard gravity [m/s^2].
STANDARD_GRAVITY = 9.81
#: Default gravity vector in world coordinates [m/s^2] (z up).
GRAVITY_WORLD = np.array([0.0, 0.0, -STANDARD_GRAVITY])

#: Closest-point / projection iterations stop when the step is below this [m].
SURFACE_TOL_M = 1e-13
#: Largest |signed distance| of a placed support foot accepted as "on the surface" [m].
PLACEMENT_TOL_M = 1e-9
#: A surface normal whose unnormalised length falls below this is "vanishing".
NORMAL_VANISH_TOL = 1e-10
#: Default start height of the vertical search of Surface.height for non-graph surfaces [m].
HEIGHT_SEARCH_START_Z_M = 2.0
#: Smallest signed distance [m] of a swing foot (a foot not in the support set) above the terrain
#: after :func:`legforce.stance.placement.place`: the swing legs are lifted to it by leg inverse
#: kinematics. legforce's choice (the seed gives no value): 2 cm, about a tenth of the shipped
#: robots' leg reach, enough to tell a lifted foot from a touching one.
SWING_CLEARANCE_M = 0.02
#: Most steps of the vertical search for the lift height of a swing foot (each step lifts by the
#: remaining clearance deficit; converges in a few steps on gentle terrain).
SWING_LIFT_MAX_STEPS = 1000
#: A placed joint may lie this far outside its position limits [rad].
JOINT_LIMIT_TOL_RAD = 1e-9
#: Newton iterations for closest points and inverse kinematics.
MAX_NEWTON_ITER = 100

#: Below this distance [m] a query point counts as lying on a stair edge or corner, and the
#: normal there falls back to the bisector of the two faces that meet.
EDGE_NORMAL_TOL_M = 1e-12
#: Candidate triangles of a mesh whose distance exceeds the smallest by less than this [m] are
#: tied; the tie is broken by the rule documented in :mod:`legforce.terrain.mesh`.
MESH_TIE_TOL_M = 1e-12
#: Barycentric slack of the vertical ray-triangle test of a mesh [-].
MESH_BARYCENTRIC_TOL = 1e-12
#: Fewest grid points per axis of a height map (bicubic interpolation needs 4).
HEIGHTMAP_MIN_POINTS = 4
#: Longest accepted terrain expression text [characters].
EXPRESSION_MAX_CHARS = 2000
#: Integer exponents above this magnitude are made floats (no exact big-integer powers).
EXPRESSION_MAX_INTEGER_EXPONENT = 64
#: Points per parameter of the coarse grid that seeds the parametric closest-point Newton.
PARAMETRIC_START_GRID = 41
#: Number of best coarse-grid points from which the parametric Newton is started.
PARAMETRIC_STARTS = 3
#: A patch parameter within this of its bound (relative to the parameter range) is "on the edge".
PARAMETER_BOUND_TOL = 1e-12
#: Tangential residual [m] below which the implicit tangent-plane iteration hands over to the
#: Lagrange-Newton refinement.
IMPLICIT_HANDOVER_TOL_M = 1e-6

#: A planar contact normal or tangent counts as a unit vector when | |v| - 1 | is below this, and
#: a tangent as perpendicular to its normal when |n . t| is below this [-].
PLANAR_UNIT_TOL = 1e-9
#: A planar equilibrium matrix is singular (a mechanism or statically indeterminate) when its
#: smallest singular value is below this fraction of its largest [-].
PLANAR_SINGULAR_RTOL = 1e-11
#: A solved planar system is rejected when a body's equilibrium residual exceeds this fraction of
#: the scale of its terms (|A| |x| + |b|) [-].
PLANAR_RESIDUAL_RTOL = 1e-9

#: The batched gait analysis (:mod:`legforce.gait.batch`) keeps an instant only when it clears
#: every threshold of the one-instant path by a margin; the others are analysed one at a time.
#: Largest foot gap left by the batched leg inverse kinematics [m].
BATCH_IK_GAP_M = 1e-11
#: Distance a joint must keep from the edge of its limits' tolerance band [rad].
BATCH_LIMIT_MARGIN_RAD = 1e-10
#: Factor by which the conditioning must clear the mechanism and singular-flexibility tests [-].
BATCH_CONDITION_MARGIN = 1e4
#: Largest condition number of the batch's basic system (one per support set) [-].
BATCH_BASIC_CONDITION = 1e8
#: Largest relative equilibrium residual of a batched force solution [-].
BATCH_RESIDUAL = 1e-9
#: Plan distance within which a support foot counts as on the line of two others [m].
BATCH_HULL_TIE_M = 1e-9
#: Shortest leg segment of a batched structure (the structure rejects 1e-9 m) [m].
BATCH_SEGMENT_M = 1e-8

#: A compliant inter-module joint turning more than this [rad] (about 3 deg) under the load
#: leaves the small-rotation hypothesis of the linear structural model: ``solve`` warns.
SMALL_ROTATION_RAD = 0.05
#: Fewest individuals of a differential-evolution population (SciPy's bound for an initial
#: population array): ``legforce.wmr.optimize`` and the ``wmr optimize --population`` option.
DE_MIN_POPULATION = 5

# -- footholds (legforce.stance.footholds; here so that the CLI's help quotes them cheaply)
#: a foothold whose ground is tilted more than this from level [deg] is refused where an
#: acceptable one is within reach: legforce's choice (tan 35 deg = 0.7, about the friction a foot
#: has; a ball resting on a stair's nosing reads about 80 deg)
FOOTHOLD_SLOPE_MAX_DEG = 35.0
#: how far from its nominal point a foot may move to an acceptable foothold [m]: legforce's
#: choice, a few centimetres within any walking robot's leg reach
FOOTHOLD_SEARCH_M = 0.08
