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

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from legforce.core.constants import FOOTHOLD_SEARCH_M, FOOTHOLD_SLOPE_MAX_DEG, PLACEMENT_TOL_M
from legforce.core.errors import TerrainInputError
from legforce.core.roots import bracketed_root
from legforce.core.vec import angle_deg
from legforce.robot.model import RobotModel
from legforce.terrain.surface import Surface

__all__ = [
    "FOOTHOLD_SEARCH_M",
    "FOOTHOLD_SLOPE_MAX_DEG",
    "FootholdChoice",
    "ball_foothold",
    "best_foothold",
    "centred_swing_sole",
    "planar_feet",
    "swing_sole_height",
]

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


#: an acceptable foothold's ground bends less than this [deg] over the patch around it (the
#: curvature half of the score): legforce's choice
FOOTHOLD_BEND_DEG = 10.0
#: the probe of a nominal foothold's normal: a point on an edge (a tread's corner) has ground of
#: other normals this close [m]
_EDGE_PROBE_M = 0.001
#: the search's rings (every centimetre out to FOOTHOLD_SEARCH_M) and points per ring
_RING_STEP_M, _RING_POINTS = 0.01, 16
#: an acceptable foothold also has acceptable ground this far around it beyond the sole offset
#: [m] (away from an edge: a ball there would rest on the edge)
_EDGE_CLEARANCE_M = 0.01


@dataclass(frozen=True)
class FootholdChoice:
    """Where a foot stands, and why.

    Attributes
    ----------
    point
        (3,) the sole's foothold [m].
    nominal_tilt_deg
        The ground's tilt from level at the nominal foothold [deg].
    tilt_deg
        The ground's tilt at the chosen one [deg].
    moved_m
        How far (horizontally) the chosen foothold is from the nominal point [m]; 0: nominal.
    acceptable
        The chosen foothold's ground is within :data:`FOOTHOLD_SLOPE_MAX_DEG` of level.
    """

    point: np.ndarray
    nominal_tilt_deg: float
    tilt_deg: float
    moved_m: float
    acceptable: bool


def _tilt_deg(surface: Surface, point: np.ndarray, up: np.ndarray) -> float:
    return angle_deg(surface.normal(point), up)


def _flat_patch(surface, point, x, y, around, radius_m, up, drop, angles, bend_deg=None) -> bool:
    """The ground around ``point`` is acceptable and flat: each foothold ``around`` from
    ``(x, y)`` within :data:`FOOTHOLD_SLOPE_MAX_DEG` of level and its normal within
    ``bend_deg`` (default :data:`FOOTHOLD_BEND_DEG`) of ``point``'s (a ball resting on an
    edge has a normal the treads around it do not), and no steeper than that rise from it (two
    treads have the same normal: the step between them is in the heights)."""
    bend_deg = FOOTHOLD_BEND_DEG if bend_deg is None else bend_deg
    normal = surface.normal(point)
    rise = around * np.tan(np.radians(FOOTHOLD_SLOPE_MAX_DEG)) + PLACEMENT_TOL_M
    for a in angles:
        near = ball_foothold(surface, x + around * np.cos(a), y + around * np.sin(a), radius_m,
                             drop)  # fmt: skip
        n = surface.normal(near)
        if angle_deg(n, up) > FOOTHOLD_SLOPE_MAX_DEG or angle_deg(n, normal) > bend_deg:
            return False
        if abs(float((near - point) @ up)) > rise:  # a step between: the treads' normals agree
            return False
    return True


def best_foothold(
    surface: Surface,
    x_m: float,
    y_m: float,
    radius_m: float,
    up: np.ndarray,
    drop: bool = False,
    toward_xy: np.ndarray | None = None,
) -> FootholdChoice:
    """The foothold a robot would choose below ``(x_m, y_m)`` (issue 25, item 2): the nominal
    one (:func:`ball_foothold`) where its ground is within :data:`FOOTHOLD_SLOPE_MAX_DEG` of
    level (``up``: against gravity); else the nearest point within :data:`FOOTHOLD_SEARCH_M`
    (rings every centimetre, 16 points each, nearest first; on a ring the flattest, then the
    one most toward ``toward_xy``, the stance's centre) whose ground is acceptable and flat a
    sole offset plus 1 cm around it (:func:`_flat_patch`: away from an edge, the slope
    and curvature terms of elevation-mapping traversability scores); else the nominal one,
    marked not acceptable."""
    nominal = ball_foothold(surface, x_m, y_m, radius_m, drop)
    tilt = _tilt_deg(surface, nominal, up)
    around = radius_m + _EDGE_CLEARANCE_M
    ring = np.linspace(0.0, 2.0 * np.pi, _RING_POINTS, endpoint=False)
    if (
        tilt <= FOOTHOLD_SLOPE_MAX_DEG
        and _flat_patch(surface, nominal, x_m, y_m, _EDGE_PROBE_M, radius_m, up, drop, ring[::4])
        and _flat_patch(
            surface, nominal, x_m, y_m, around, radius_m, up, drop, ring[::2], bend_deg=180.0
        )
    ):  # the nominal foothold stays off an edge (its normal continuous within a millimetre)
        return FootholdChoice(nominal, tilt, tilt, 0.0, True)  # and where the ground is not steep
    steps = round(FOOTHOLD_SEARCH_M / _RING_STEP_M)
    inward = np.zeros(2) if toward_xy is None else np.asarray(toward_xy, float) - (x_m, y_m)
    for distance in _RING_STEP_M * np.arange(1, steps + 1):
        found = []
        for angle in ring:
            x, y = x_m + distance * np.cos(angle), y_m + distance * np.sin(angle)
            point = ball_foothold(surface, x, y, radius_m, drop)
            here = _tilt_deg(surface, point, up)
            if here > FOOTHOLD_SLOPE_MAX_DEG:
                continue
            if _flat_patch(surface, point, x, y, around, radius_m, up, drop, ring[::2]):
                alignment = float(inward @ (np.cos(angle), np.sin(angle)))
                found.append((round(here, 1), -round(alignment, 9), point, here))
        if found:  # the flattest, then the one most toward ``toward_xy`` (mirror feet alike)
            _, _, point, here = min(found, key=lambda c: (c[0], c[1]))
            return FootholdChoice(point, tilt, here, float(distance), True)
    return FootholdChoice(nominal, tilt, tilt, 0.0, False)
