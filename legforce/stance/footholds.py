"""Where a foot stands and how high a swing foot must pass: footholds of ball feet on any terrain.

A foot with a sole offset ``r`` (a ball foot's radius, or the sidecar's ``offset``) touches the
terrain with its sole, ``origin - r n``. Its foothold below a nominal point ``(x, y)``:

* the vertical projection ``p = (x, y, h(x, y))`` of the point, the ball's centre then at
  ``p + r n(p)``, where the ball fits there: no point of the terrain is nearer the centre than
  ``r`` (every smooth terrain of curvature radius above ``r``);
* otherwise (the ball would cut into a stair's riser beside a tread, or into a concave corner),
  and for a leg that cannot move its foot across its own plane (a planar leg of 2 parallel joints,
  e.g. Solo-8's: the ball's centre must stay above the nominal point, in the leg's plane), the
  ball is lowered vertically over ``(x, y)`` until it touches the terrain: its centre at the
  height where the signed distance equals ``r``, its sole the terrain point nearest the centre.

A swing foot's sole follows its arch above the terrain below it; where a ball foot resting with its
sole on that arch point would cut into the terrain (beside a riser), the arch is raised onto the
highest terrain within ``r`` plus a margin of the point horizontally (:func:`swing_sole_height`),
so the swing clears risers as well as treads. A point foot (``r = 0``) keeps its arch.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from legforce.core.constants import PLACEMENT_TOL_M
from legforce.core.errors import TerrainInputError
from legforce.core.roots import bracketed_root
from legforce.robot.model import RobotModel
from legforce.terrain.surface import Surface

__all__ = ["ball_foothold", "centred_swing_sole", "planar_feet", "swing_sole_height"]

#: relative singular value below which a leg's translational Jacobian counts as rank-deficient
_RANK_TOL = 1e-9
#: spacing of the terrain samples around a swing foot beside a riser [m]: legforce's choice
_FLOOR_SAMPLE_M = 0.005
#: horizontal margin beyond the sole offset over which the swing floor looks for the terrain's
#: highest point [m]: legforce's choice (a riser is not grazed)
SWING_FLOOR_MARGIN_M = 0.005


def planar_feet(robot: RobotModel) -> frozenset[str]:
    """Feet whose leg joints cannot move them in every direction: the (3, leg joints)
    translational Jacobian of the foot frame has rank below 3 at the nominal stance and at a
    second configuration, every leg joint turned by a fixed 0.1 to 0.2 rad from it (so that a
    3-joint leg that happens to stand at a singularity, e.g. straight, is not taken for planar).
    E.g. Solo-8's 2-joint legs, whose feet move only in their sagittal plane."""
    model = robot.model
    turned = np.zeros(model.nv)
    turned[6:] = 0.1 + 0.1 * ((np.arange(model.nv - 6) * 0.618034) % 1.0)  # fixed, not random
    configurations = (robot.q_stance, pin.integrate(model, robot.q_stance, turned))
    deficient = [_rank_deficient_feet(robot, q) for q in configurations]
    return frozenset.intersection(*deficient)


def _rank_deficient_feet(robot: RobotModel, q: np.ndarray) -> frozenset[str]:
    """Feet whose leg's translational Jacobian at ``q`` has rank below 3."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    out = set()
    for foot in robot.feet:
        columns = [model.joints[model.getJointId(j)].idx_v for j in foot.leg_joints]
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        jac = pin.getFrameJacobian(model, data, foot.frame_id, frame)[:3, columns]
        s = np.linalg.svd(jac, compute_uv=False) if jac.size else np.zeros(0)
        if len(s) < 3 or s[2] <= _RANK_TOL * max(float(s[0]), 1e-300):
            out.add(foot.name)
    return frozenset(out)


def ball_foothold(
    surface: Surface, x_m: float, y_m: float, radius_m: float, drop: bool = False
) -> np.ndarray:
    """(3,) the sole's foothold of a foot of sole offset ``radius_m`` below ``(x_m, y_m)``
    (module docstring): the vertical projection where the ball fits and ``drop`` is not asked,
    else the touching point of the ball lowered vertically over the point.

    Raises
    ------
    TerrainInputError
        No height where the ball touches is found within 50 m above the terrain.
    """
    z_m = surface.height(x_m, y_m)
    vertical = np.array([x_m, y_m, z_m])
    if radius_m <= 0.0:
        return vertical
    if not drop:
        centre = vertical + radius_m * surface.normal(vertical)
        if surface.signed_distance(centre) >= radius_m - PLACEMENT_TOL_M:
            return vertical

    def gap(z: float) -> float:  # signed distance of the centre beyond the radius [m]
        return surface.signed_distance(np.array([x_m, y_m, z])) - radius_m

    low, step = z_m + radius_m, radius_m
    if gap(low) >= 0.0:  # the ball touches where the vertical projection says (to rounding)
        low = z_m
    high = low + step
    while gap(high) < 0.0:
        step *= 2.0
        high = low + step
        if step > 50.0:
            raise TerrainInputError(
                f"terrain {surface.name}: no resting height of a {radius_m:g} m ball foot over "
                f"x={x_m:.4g}, y={y_m:.4g} m within 50 m"
            )
    z = bracketed_root(gap, low, high, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return surface.closest_point(np.array([x_m, y_m, z]))


def swing_sole_height(
    surface: Surface, x_m: float, y_m: float, arch_m: float, radius_m: float
) -> float:
    """Height [m] of a swing foot's sole over ``(x_m, y_m)``, ``arch_m`` above the terrain:
    ``h(x, y) + arch_m`` where a ball of sole offset ``radius_m`` resting with its sole there is
    clear of the terrain, else ``arch_m`` above the highest terrain within ``radius_m +``
    :data:`SWING_FLOOR_MARGIN_M` horizontally (sampled on rings ``_FLOOR_SAMPLE_M`` apart, at
    least 8 points per ring)."""
    z_m = surface.height(x_m, y_m) + arch_m
    if radius_m <= 0.0:
        return z_m
    sole = np.array([x_m, y_m, z_m])
    centre = sole + radius_m * surface.normal(sole)
    if surface.signed_distance(centre) >= radius_m - PLACEMENT_TOL_M:
        return z_m
    reach = radius_m + SWING_FLOOR_MARGIN_M
    top = surface.height(x_m, y_m)
    rings = max(1, int(np.ceil(reach / _FLOOR_SAMPLE_M)))
    for k in range(1, rings + 1):
        rho = reach * k / rings
        count = max(8, int(np.ceil(2.0 * np.pi * rho / _FLOOR_SAMPLE_M)))
        for a in np.arange(count) * (2.0 * np.pi / count):
            top = max(top, surface.height(x_m + rho * np.cos(a), y_m + rho * np.sin(a)))
    return float(top) + arch_m


def centred_swing_sole(
    surface: Surface,
    x_m: float,
    y_m: float,
    z_m: float,
    arch_m: float,
    radius_m: float,
    iterations: int = 8,
) -> np.ndarray:
    """(3,) swing target of a planar leg's ball foot: the sole ``s`` whose ball centre
    ``c = s + r n(s)`` (the frame-origin target, ``n`` the normal of the terrain point nearest
    ``s``) lies over ``(x_m, y_m)``, so that the origin stays in the leg's plane, at the higher of
    ``z_m + r`` and ``arch_m`` above the centre of the ball resting there (:func:`ball_foothold`
    lowered over the point): clear of the terrain. Fixed-point iteration ``s = c - r n(s)`` from
    ``s = c - r e_z`` (the normal varies slowly over a ball's radius; ``iterations`` steps)."""
    if radius_m <= 0.0:
        return np.array([x_m, y_m, z_m])
    rest = ball_foothold(surface, x_m, y_m, radius_m, drop=True)
    rest_z = float(rest[2] + radius_m * surface.normal(rest)[2])
    centre = np.array([x_m, y_m, max(z_m + radius_m, rest_z + arch_m)])
    sole = centre - np.array([0.0, 0.0, radius_m])
    for _ in range(iterations):
        sole = centre - radius_m * surface.normal(sole)
    return sole
