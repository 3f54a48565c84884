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
#: Newton iterations for closest points and inverse kinematics.
MAX_NEWTON_ITER = 100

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
