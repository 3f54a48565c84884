"""Stance placement: put a robot on a terrain (seed 001, section 3, transformation equations).

Two problems, both solved by Gauss-Newton / Levenberg-Marquardt from a base-pose guess:

* :func:`place_on_terrain` (joint angles given): the 6-DOF base pose ``(p, R)`` such that every
  support foot lies on the surface, ``sd(p + R b_i) = 0`` with ``b_i`` the foot in the base frame
  (the seed's ``[xi eta zeta 1]^T = A A_0 A_1 A_2 A_3 r_4``, solved for ``A``).
* :func:`place_on_footholds` (footholds given): leg inverse kinematics and the base pose together,
  ``foot_i(q) = target_i``, bounded by the joint limits, with base motion weighted so the legs
  do the reaching.

:func:`place` is the high-level entry point the CLI uses: it derives footholds from the nominal
stance projected vertically onto the terrain, then solves one of the two problems, then lifts
every swing foot (not in the support set) to :data:`~legforce.core.constants.SWING_CLEARANCE_M`
above
the terrain by that leg's inverse kinematics within its joint limits (:func:`lift_swing_feet`).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from legforce.core.constants import (
    MAX_NEWTON_ITER,
    PLACEMENT_TOL_M,
    SWING_CLEARANCE_M,
    SWING_LIFT_MAX_STEPS,
)
from legforce.core.errors import PlacementError
from legforce.core.threads import single_blas_thread
from legforce.robot.model import RobotModel
from legforce.stance.footholds import (
    FOOTHOLD_SEARCH_M,
    FOOTHOLD_SLOPE_MAX_DEG,
    FootholdChoice,
    ball_foothold,
    best_foothold,
    planar_feet,
)
from legforce.stance.placement_ik import (
    _check_limits,
    _finish,
    _leg_columns,
    _Limits,
    _lm_step,
    _solve_ik,
    place_feet,
    place_on_footholds,
    place_on_terrain,
)
from legforce.stance.placement_types import (
    FootPlacement,
    JointLimitError,
    Placement,
    SwingClearanceError,
    feet_in_base,
    level_rotation,
    support_feet,
)
from legforce.terrain.surface import Surface

__all__ = [
    "FootPlacement",
    "JointLimitError",
    "Placement",
    "SwingClearanceError",
    "feet_in_base",
    "level_rotation",
    "lift_swing_feet",
    "place",
    "place_feet",
    "place_on_footholds",
    "place_on_terrain",
    "support_feet",
]

log = logging.getLogger(__name__)


# -- swing feet lifted clear of the terrain ------------------------------------------------------
def lift_swing_feet(placement: Placement, clearance_m: float = SWING_CLEARANCE_M) -> Placement:
    """Lift every swing foot less than ``clearance_m`` above the terrain to that clearance.

    Each such foot is moved by its own leg's joints only, within their limits; the base, the
    support legs and the swing feet already clear stay as they are. First the foot goes straight
    up (against gravity) to the lowest point of that vertical line with signed distance
    ``clearance_m`` (leg inverse kinematics); where the limits stop it short of that point, the
    leg then climbs the signed distance itself (damped Gauss-Newton on ``clearance_m - sd``,
    gradient ``n^T J_foot``), wherever the foot ends.

    Raises
    ------
    SwingClearanceError
        A swing foot stays below ``clearance_m`` (less ``PLACEMENT_TOL_M``) at the best
        configuration the search finds within its joint limits (names the foot and the distance
        reached there).
    PlacementError
        A negative ``clearance_m``.
    """
    if not clearance_m >= 0.0:
        raise PlacementError(f"swing clearance must be >= 0 m, got {clearance_m:.4g} m")
    robot, surface = placement.robot, placement.surface
    low = [f for f in placement.feet if not f.support]
    low = [f for f in low if f.contact.signed_distance < clearance_m - PLACEMENT_TOL_M]
    if not low:
        return placement
    up = -np.asarray(surface.gravity, dtype=float) / np.linalg.norm(surface.gravity)
    q, iterations = placement.q.copy(), placement.iterations
    origins = robot.foot_positions(q)
    for foot in low:
        sole = robot.foot(foot.name).sole_m  # the sole's clearance: the origin's less sole
        origin = origins[robot.foot_names.index(foot.name)]
        target = _lift_target(surface, origin, up, clearance_m + sole)
        q, _, more = _solve_ik(robot, (foot.name,), target[None], q, 0.0, clamp_limits=True)
        iterations += more
        q, reached, more = _climb_clearance(robot, surface, foot.name, q, clearance_m + sole)
        reached -= sole
        iterations += more
        if reached < clearance_m - PLACEMENT_TOL_M:
            raise SwingClearanceError(foot.name, clearance_m, reached, surface.name)
        log.debug("swing foot %s lifted to %.4g m above the terrain", foot.name, reached)
    _check_limits(robot, q)
    return _finish(robot, surface, q, placement.support, placement.mode, iterations)


def _climb_clearance(
    robot: RobotModel, surface: Surface, foot: str, q: np.ndarray, clearance_m: float
) -> tuple[np.ndarray, float, int]:
    """Raise the signed distance of ``foot`` to ``clearance_m`` by its leg's joints within their
    limits (nothing to do when it is there already).

    Returns the configuration, the foot's signed distance there [m] and the iteration count.
    """
    model, data = robot.model, robot.model.createData()
    frame_id = robot.foot(foot).frame_id
    scale = _leg_columns(robot, (foot,))
    limits = _Limits.of(robot, scale)

    def clearance(q: np.ndarray):
        pin.framesForwardKinematics(model, data, q)
        return surface.query(data.oMf[frame_id].translation)

    query, damping, iterations = clearance(q), 1e-6, 0
    for iterations in range(1, 4 * MAX_NEWTON_ITER + 1):  # noqa: B007 - count kept
        deficit = clearance_m - query.signed_distance
        if deficit <= 1e-3 * PLACEMENT_TOL_M:
            break
        pin.computeJointJacobians(model, data, q)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        jac = pin.getFrameJacobian(model, data, frame_id, frame)[:3]
        row = -query.normal[None] @ jac  # d(deficit)/dv, (1, nv)
        dq = _lm_step(row, scale, np.array([deficit]), damping)
        frozen = limits.blocked(q, dq)
        if frozen.any():
            dq = _lm_step(row, np.where(frozen, 0.0, scale), np.array([deficit]), damping)
        q_new = limits.clip(pin.integrate(model, q, dq))
        query_new = clearance(q_new)
        if query_new.signed_distance > query.signed_distance:
            q, query, damping = q_new, query_new, max(damping / 10.0, 1e-14)
        else:
            damping *= 10.0
            if damping > 1e6:
                break
    return q, float(query.signed_distance), iterations


def _lift_target(
    surface: Surface, foot_world_m: np.ndarray, up: np.ndarray, clearance_m: float
) -> np.ndarray:
    """The lowest point ``foot + h up`` (``h >= 0``) with signed distance ``clearance_m``.

    The signed distance changes by at most ``dh`` over a rise ``dh`` (it is 1-Lipschitz), so a
    rise by the remaining deficit never passes the lowest such point: the rises add up to it
    (one step on a level plane, a few on gentle slopes).
    """
    height = 0.0
    for _ in range(SWING_LIFT_MAX_STEPS):
        deficit = clearance_m - surface.signed_distance(foot_world_m + height * up)
        if deficit <= 1e-3 * PLACEMENT_TOL_M:
            break
        height += deficit
    return foot_world_m + height * up


# -- the high-level entry point -----------------------------------------------------------------
def _log_choice(foot: str, choice: FootholdChoice) -> None:
    """An info line for a moved foothold, a warning where no acceptable one is in reach."""
    if not choice.acceptable:
        log.warning(
            "foot %s stands on ground tilted %.0f deg from level (an edge or a steep face) and "
            "no foothold within %.2f m has ground within %.0f deg of level; kept (--footholds "
            "nominal keeps every foot where its nominal point falls)",
            foot,
            choice.nominal_tilt_deg,
            FOOTHOLD_SEARCH_M,
            FOOTHOLD_SLOPE_MAX_DEG,
        )
    elif choice.moved_m > 0.0:
        log.info(
            "foot %s moved %.3f m off an edge or a steep face (its nominal foothold's ground "
            "tilted %.0f deg) to flat ground tilted %.0f deg",
            foot,
            choice.moved_m,
            choice.nominal_tilt_deg,
            choice.tilt_deg,
        )


@single_blas_thread()
def place(
    robot: RobotModel,
    surface: Surface,
    support: Sequence[str] | None = None,
    at_xy: tuple[float, float] = (0.0, 0.0),
    yaw_rad: float = 0.0,
    base_height_m: float | None = None,
    keep_joints: bool = False,
    joint_angles: dict[str, float] | None = None,
    swing_clearance_m: float | None = SWING_CLEARANCE_M,
    footholds: str = "best",
) -> Placement:
    """Place ``robot`` on ``surface`` from its nominal stance, swing feet lifted clear.

    The base starts level (its z axis against gravity) with heading ``yaw_rad``, translated so
    that the centroid of the support feet lies over ``at_xy``. Footholds are the nominal feet
    projected vertically onto the terrain; the base is set ``base_height_m`` (default: the nominal
    stance height) above their mean height. Then either the legs reach the footholds
    (:func:`place_on_footholds`, default) or, with ``keep_joints``, the joint angles are kept and
    the base pose is solved (:func:`place_on_terrain`). Last, every swing foot (not in the support
    set, in either mode) less than ``swing_clearance_m`` above the terrain is lifted to it by its
    own leg's joints (:func:`lift_swing_feet`).

    Parameters
    ----------
    support
        Support feet (default all).
    at_xy
        Where the support-feet centroid stands, world x, y [m].
    yaw_rad
        Heading of the base about the vertical [rad].
    base_height_m
        Height of the base origin above the mean foothold height [m]. When given, the base
        stays there and a foot that cannot reach raises :class:`ReachError`, except where the
        joint limits are the cause: then the height, roll and pitch give way (logged); by
        default the base may move where a leg cannot reach within its limits.
    keep_joints
        Keep the joint angles and solve the base pose only.
    joint_angles
        Joint name -> angle [rad] overriding the nominal stance.
    swing_clearance_m
        Smallest signed distance of a swing foot above the terrain [m]; ``None``: swing legs
        keep their angles (a warning is logged for a foot inside the terrain).
    footholds
        ``best`` (default): a support foot whose nominal foothold's ground is tilted more than
        :data:`~legforce.stance.footholds.FOOTHOLD_SLOPE_MAX_DEG` from level (a stair's
        nosing, a steep face) moves to the nearest acceptable foothold within
        :data:`~legforce.stance.footholds.FOOTHOLD_SEARCH_M`, away from edges
        (:func:`~legforce.stance.footholds.best_foothold`; logged), and a warning names the
        foot and the tilt where there is none; ``nominal``: the nominal footholds as they are.
        With ``keep_joints`` the feet stand where the kept angles put them: no choice.

    Raises
    ------
    JointLimitError
        A support foot reaches its foothold only with a joint beyond its limit.
    ReachError
        A support foot cannot reach its foothold even without limits.
    SwingClearanceError
        A swing foot cannot be lifted to ``swing_clearance_m`` within its joint limits.
    """
    names = support_feet(robot, support)
    index = [robot.foot_names.index(n) for n in names]
    q = robot.configuration(np.zeros(3), np.eye(3), joint_angles)
    R = level_rotation(surface.gravity, yaw_rad)
    feet_base = feet_in_base(robot, q)
    arms = feet_base @ R.T
    up = R[:, 2]
    offset = np.array([at_xy[0], at_xy[1], 0.0]) - np.append(arms[index, :2].mean(axis=0), 0.0)
    soles = float(robot.sole_offsets[index].mean())  # the nominal frame origins that far up
    height = float(-(arms[index] @ up).mean()) + soles if base_height_m is None else base_height_m
    if height <= 0.0:
        raise PlacementError(f"base height must be positive, got {height:.4g} m")
    if footholds not in ("best", "nominal"):
        raise PlacementError(f"footholds must be 'best' or 'nominal', got {footholds!r}")
    chosen: dict[str, np.ndarray] = {}
    planar = planar_feet(robot)
    for k, name in zip(
        index, names, strict=True
    ):  # the soles' footholds (legforce.stance.footholds)
        xy = arms[k] + offset
        radius = robot.foot(name).sole_m
        if footholds == "nominal" or keep_joints:  # kept joints: the feet go where they go
            chosen[name] = ball_foothold(surface, xy[0], xy[1], radius, drop=name in planar)
            continue
        choice = best_foothold(
            surface, xy[0], xy[1], radius, up, drop=name in planar, toward_xy=np.asarray(at_xy)
        )
        _log_choice(name, choice)
        chosen[name] = choice.point
    mean_z = float(np.mean([f[2] for f in chosen.values()]))
    base = offset + np.array([0.0, 0.0, mean_z + height])
    q = robot.configuration(base, R, joint_angles)
    warn = swing_clearance_m is None
    if keep_joints:
        placement = place_on_terrain(robot, surface, q, names, warn_swing=warn)
    else:
        move_base = base_height_m is None
        placement = place_on_footholds(robot, surface, chosen, q, move_base, warn_swing=warn)
    return placement if warn else lift_swing_feet(placement, swing_clearance_m)
