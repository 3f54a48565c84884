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
#: Newton iterations for closest points and inverse kinematics.
MAX_NEWTON_ITER = 100
