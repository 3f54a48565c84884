"""Gait plans: what each foot and the body do at every instant (seed 001, section 5).

A gait gives every foot a phase offset in the cycle and a duty factor ``beta`` (the fraction of
the cycle it supports). The body moves at constant speed ``v`` along its heading; over one cycle
of period ``T`` it advances the stride ``lambda = v T``, and each foot, while swinging for
``(1 - beta) T``, moves ``lambda`` ahead on a sine arch of height ``step_height``. A support
foot stays on its foothold, chosen so that the foot is at its nominal position at the middle of
its support phase. Footholds are projected vertically onto the terrain; the base stays level at
``body_height`` above the mean height of the support footholds; the legs reach their targets by
inverse kinematics through Pinocchio.

Gaits: ``tripod`` (an even number of legs, 6 or more), ``wave`` (4 legs or more) and ``swinging``
(4 legs), for any foot names: the lift-off order comes from the feet's positions or the robot's
``gait_order`` (:func:`gait_order`). The plan starts with the feet's centroid at ``start_xy_m``
and the heading ``yaw_rad``. The
seed's two remedies for a centre of mass that would leave the support triangle of a quadruped
(the maths in :mod:`legforce.gait.shift`):

* the **waved gait** is the wave gait with the body shift (on by default for the quadruped):
  while every foot supports, before a leg lifts, the base moves horizontally away from that leg,
  so that the vertical projection of the centre of mass lies ``shift_margin_m`` inside the
  support polygon of the feet that hold the robot during the swing; the projection follows a
  zig-zag. It needs phases with every foot down (a quadruped duty factor above 0.75);
* the **swinging gait** tilts the platform instead: before a leg lifts it is extended and the
  diagonally opposite leg compressed, so the platform rocks (roll and pitch) about a horizontal
  axis through the ground point below the centre of mass and the projection moves the same way.
  The load tilts with the platform: the seed rules this gait out when the load must stay
  horizontal.

The shift or tilt is planned from the centre of mass of the nominal stance. The body shift moves
the base by ``G^-1`` times the planned centre-of-mass shift, ``G`` the centre of mass's response to
a base translation with the feet held (:func:`com_gain`: the legs, whose feet stay, follow the
base only in part; seed-math 2.5 takes them as light next to the platform, but the shipped
quadruped's legs are a third of its mass and Centauro's nearly half). The swing legs' own motion
is not planned for, and the analysis measures the true margin.
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from legforce.core.errors import InputError, UnknownNameError
from legforce.gait.shift import (
    Swing,
    check_all_support_phases,
    critical_direction,
    minimal_shift,
    schedule,
    swings,
    tilt_vector,
)
from legforce.robot.model import RobotModel
from legforce.stance.footholds import (
    ball_foothold,
    centred_swing_sole,
    planar_feet,
    swing_sole_height,
)
from legforce.stance.placement import feet_in_base, level_rotation
from legforce.stance.placement_ik import _wheel_rows
from legforce.terrain.surface import Surface

__all__ = [
    "GAITS",
    "GaitParameters",
    "GaitPlan",
    "com_gain",
    "feet_by_side",
    "gait_order",
    "gait_phases",
    "plan_gait",
]

log = logging.getLogger(__name__)

#: Per gait: the default duty factor ``duty``; ``legs``: the numbers of legs it is defined for
#: (a description for the messages and a test); ``body_shift``: the numbers of legs whose
#: default is the body shift; ``tilt``: the centre of mass is moved by tilting the platform
#: (the swinging gait), not by shifting it. The phases come from the lift-off order
#: (:func:`gait_order`, :func:`gait_phases`).
GAITS: dict[str, dict[str, object]] = {
    "tripod": {"duty": 0.5, "legs": "an even number of legs, 6 or more"},
    "wave": {"duty": 5 / 6, "legs": "4 legs or more", "body_shift": (4,)},
    "swinging": {"duty": 5 / 6, "legs": "4 legs", "tilt": True},
}

#: Two feet on one side closer than this along the heading, or a foot closer than this to the
#: centre line, cannot be ordered from positions: give ``gait_order`` [m].
ORDER_TIE_M = 1e-6


def _legs_fit(gait: str, n: int) -> bool:
    if gait == "tripod":
        return n >= 6 and n % 2 == 0
    if gait == "wave":
        return n >= 4
    return n == 4


def gait_order(robot: RobotModel) -> tuple[str, ...]:
    """The feet in the wave gait's lift-off order.

    The robot's ``gait_order`` if its description gives one; else from the feet's positions
    (:func:`feet_by_side`): each side rear to front, the sides one after the other; the left
    side first on a 4-legged robot (the crawl gait ``LH, LF, RH, RF``), the right side first
    otherwise (the hexapod's wave ``RH, RM, RF, LH, LM, LF``). These two conventions keep
    legforce's earlier gait tables (the seed names no order).

    Raises
    ------
    InputError
        No ``gait_order`` and the positions cannot order the feet (:func:`feet_by_side`).
    """
    given = getattr(robot.spec, "gait_order", None)
    if given:
        return tuple(given)
    left, right = feet_by_side(robot)
    sides = (left, right) if len(robot.feet) == 4 else (right, left)
    return tuple(name for side in sides for name in reversed(side))


def feet_by_side(robot: RobotModel) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The left and the right feet, each front to rear, from the nominal stance in the base
    frame, level (x forward, y left, about the feet's centroid).

    Raises
    ------
    InputError
        A foot on the centre line, or two feet of one side level along the heading (within
        :data:`ORDER_TIE_M`, times the robot's half-size in metres when that exceeds 1 m):
        give ``gait_order``.
    """
    nominal = feet_in_base(robot, robot.q_stance)
    xy = nominal[:, :2] - nominal[:, :2].mean(axis=0)
    tie = max(float(np.abs(xy).max()), 1.0) * ORDER_TIE_M
    left: list[tuple[float, str]] = []
    right: list[tuple[float, str]] = []
    for name, (x, y) in zip(robot.foot_names, xy, strict=True):
        if abs(y) <= tie:
            raise InputError(
                f"robot {robot.name}: foot {name} is on the centre line (y = {y:.3g} m in the "
                "base frame): give the lift-off order as gait_order in the robot description"
            )
        (left if y > 0 else right).append((-float(x), name))
    for side in (left, right):
        side.sort()
        for (x0, a), (x1, b) in itertools.pairwise(side):
            if x1 - x0 <= tie:
                raise InputError(
                    f"robot {robot.name}: feet {a} and {b} are level along the heading: give "
                    "the lift-off order as gait_order in the robot description"
                )
    return tuple(n for _, n in left), tuple(n for _, n in right)


def gait_phases(robot: RobotModel, gait: str) -> tuple[dict[str, float], float]:
    """Lift-off phase of every foot and the default duty factor of ``gait`` for ``robot``.

    The wave and swinging gaits lift the ``i``-th foot of the lift-off order
    (:func:`gait_order`, ``n`` feet) at phase ``i / n``. The tripod (alternating) gait lifts,
    at phase 0, the left front foot and every second foot behind it on the left with the
    right feet between them (:func:`feet_by_side`), the others at 1/2 (on the hexapod
    ``LF, RM, LH`` then ``RF, LM, RH``); with a ``gait_order``, its 2nd, 4th, 6th ... feet at
    phase 0 and the 1st, 3rd, 5th ... at 1/2 (the same groups for the hexapod's wave order).

    Raises
    ------
    UnknownNameError
        ``gait`` is not one of :data:`GAITS`.
    InputError
        The gait is not defined for this robot's number of legs (e.g. the swinging gait on a
        hexapod), or the positions cannot order the feet (:func:`feet_by_side`).
    """
    if gait not in GAITS:
        raise UnknownNameError(f"unknown gait {gait!r} (expected one of: {', '.join(GAITS)})")
    spec = GAITS[gait]
    n = len(robot.feet)
    if not _legs_fit(gait, n):
        raise InputError(
            f"gait {gait} is defined for {spec['legs']}; robot {robot.name} has {n} feet"
        )
    duty = float(spec["duty"])  # type: ignore[arg-type]
    if gait != "tripod":
        return {foot: i / n for i, foot in enumerate(gait_order(robot))}, duty
    given = getattr(robot.spec, "gait_order", None)
    if given:
        return {foot: 0.5 if i % 2 == 0 else 0.0 for i, foot in enumerate(given)}, duty
    left, right = feet_by_side(robot)
    first = set(left[0::2]) | set(right[1::2])
    return {foot: 0.0 if foot in first else 0.5 for foot in robot.foot_names}, duty


@dataclass(frozen=True)
class GaitParameters:
    """What the gait asks for (seed 001, section 5).

    Attributes
    ----------
    step_length
        The stride, advance of the body per cycle [m].
    step_height
        Height of the swing arch [m].
    duty
        Duty factor (default: the gait's, :data:`GAITS`).
    speed
        Body speed [m/s].
    body_height
        Base height above the mean support foothold [m] (default: the nominal stance height
        above the soles, as :func:`legforce.stance.placement.place` puts it: the frame origins'
        height
        plus the mean ball radius or sole offset).
    instants, cycles
        Instants per cycle and number of cycles.
    body_shift
        Shift the base away from each leg before it lifts (the waved gait). Default: on for the
        quadruped wave gait, off otherwise; not with the swinging gait, which tilts instead.
    shift_margin_m
        How far inside the support polygon of a swing the shift or tilt puts the projected
        centre of mass, modelled with the nominal-stance centre of mass [m]. The default 0.02 m
        is legforce's choice (the seed gives none): a tenth of the shipped quadruped's
        platform width, reached by the swinging gait with a tilt under the seed's 0.174533 rad.
    swing_tilt_rad
        Platform tilt of the swinging gait [rad]. Default: per swing, the smallest tilt that
        puts the centre of mass ``shift_margin_m`` inside the support triangle (legforce's
        choice; logged at INFO).
    start_xy_m
        Where the nominal feet's centroid stands at t = 0, world x and y [m] (as ``place``'s
        ``at_xy``).
    yaw_rad
        Heading of the base and of the walk, about the up axis [rad].
    """

    step_length: float = 0.10
    step_height: float = 0.04
    duty: float | None = None
    speed: float = 0.05
    body_height: float | None = None
    instants: int = 48
    cycles: int = 1
    body_shift: bool | None = None
    shift_margin_m: float = 0.02
    swing_tilt_rad: float | None = None
    start_xy_m: tuple[float, float] = (0.0, 0.0)
    yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        for name in ("step_length", "step_height", "speed"):
            if not getattr(self, name) > 0:
                raise InputError(f"gait: {name} must be positive, got {getattr(self, name)}")
        if self.duty is not None and not 0.5 <= self.duty < 1.0:
            raise InputError(f"gait: the duty factor must be in [0.5, 1), got {self.duty}")
        if self.instants < 4 or self.cycles < 1:
            raise InputError("gait: need at least 4 instants per cycle and 1 cycle")
        if not 0.0 <= self.shift_margin_m < np.inf:
            raise InputError(f"gait: the shift margin must be >= 0 m, got {self.shift_margin_m}")
        if not (np.all(np.isfinite(self.start_xy_m)) and np.isfinite(self.yaw_rad)):
            raise InputError("gait: the start position and the heading must be finite")
        if self.swing_tilt_rad is not None and not 0.0 <= self.swing_tilt_rad < np.pi / 2:
            raise InputError(
                f"gait: the swing tilt must be in [0, pi/2) rad, got {self.swing_tilt_rad}"
            )


def _com_motion(robot: RobotModel, gait: str, params: GaitParameters) -> str | None:
    """``"tilt"`` (swinging gait), ``"shift"`` (body shift) or ``None``."""
    spec = GAITS[gait]
    if spec.get("tilt"):
        if params.body_shift:
            raise InputError(
                f"gait {gait} tilts the platform instead of shifting it: drop the body shift"
            )
        return "tilt"
    if params.swing_tilt_rad is not None:
        raise InputError(f"gait {gait}: a swing tilt is for the swinging gait only")
    default = len(robot.feet) in spec.get("body_shift", ())  # type: ignore[operator]
    return "shift" if (default if params.body_shift is None else params.body_shift) else None


def _foot_target(
    nominal_xy: np.ndarray, phase: float, beta: float, stride: float, body_x: float, t_frac: float
) -> tuple[bool, np.ndarray, float]:
    """(support?, plan position, swing progress) of a foot at cycle fraction ``t_frac``."""
    local = (t_frac - phase) % 1.0  # 0 at lift-off
    swing = 1.0 - beta
    if local >= swing:  # supporting: the foothold puts the foot at nominal at mid-support
        to_mid = swing + beta / 2 - local  # cycles from now to the middle of this support
        return True, np.array([nominal_xy[0] + body_x + stride * to_mid, nominal_xy[1]]), 0.0
    s = local / swing  # swing progress 0..1 from the previous foothold to the next
    start = nominal_xy[0] + body_x - stride * (local + beta / 2)
    end = nominal_xy[0] + body_x + stride * (swing - local + beta / 2)
    return False, np.array([start + s * (end - start), nominal_xy[1]]), s


@dataclass(frozen=True)
class GaitPlan:
    """What the gait asks for at every instant, before any kinematics or forces.

    ``targets_world_m[k, i]`` is foot ``i``'s target at instant ``k`` (its foothold while it
    supports, a point of its swing arch otherwise); ``base_world_m[k]`` the base position and
    ``base_rotation[k]`` the base orientation (world from base; level, heading along +x, unless
    the gait tilts the body).
    """

    gait: str
    foot_names: tuple[str, ...]
    times_s: np.ndarray  # (n,)
    support: np.ndarray  # (n, feet) bool
    targets_world_m: np.ndarray  # (n, feet, 3)
    base_world_m: np.ndarray  # (n, 3)
    base_rotation: np.ndarray  # (n, 3, 3)
    #: the base height was asked for (``body_height``): it stays, except where the joint limits
    #: leave a foot short; by default it gives way where a leg cannot reach (as ``place``'s)
    height_given: bool = False

    def support_names(self, k: int) -> list[str]:
        return [f for f, on in zip(self.foot_names, self.support[k], strict=True) if on]


def plan_gait(
    robot: RobotModel, surface: Surface, gait: str, parameters: GaitParameters | None = None
) -> GaitPlan:
    """Support sets, foot targets and base poses over ``cycles`` cycles (module docstring).

    Raises
    ------
    UnknownNameError, InputError
        An unknown gait, a gait not defined for this robot, or a body shift or swinging gait
        whose duty factor leaves no phase with every foot down.
    """
    params = parameters or GaitParameters()
    phases, default_duty = gait_phases(robot, gait)
    beta = params.duty if params.duty is not None else default_duty
    motion = _com_motion(robot, gait, params)
    radii, planar = robot.sole_offsets, planar_feet(robot)
    if motion == "tilt" and planar:
        raise InputError(
            f"gait {gait}: robot {robot.name}'s legs {', '.join(sorted(planar))} are planar (their "
            "joints move the foot only in the leg's plane): they cannot follow the platform's "
            "tilt; use the wave gait (its body shift stays in the legs' planes)"
        )
    period = params.step_length / params.speed
    nominal = feet_in_base(robot, robot.q_stance) @ level_rotation(surface.gravity).T
    R = level_rotation(surface.gravity, params.yaw_rad)  # world from the level, headed base
    centre = nominal[:, :2].mean(axis=0)
    soles = float(robot.sole_offsets.mean())  # the base above the soles, as place() puts it
    height = params.body_height if params.body_height is not None else -nominal[:, 2].mean() + soles
    height = float(height)
    feet = robot.foot_names
    c, s_ = np.cos(params.yaw_rad), np.sin(params.yaw_rad)
    heading = np.array([[c, -s_], [s_, c]])  # world x-y from plan x-y (x: the heading)
    start = np.asarray(params.start_xy_m, dtype=float)

    def at(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Support mask, foot targets and level base position (world) at time ``t`` [s]."""
        t_frac, body_x = (t / period) % 1.0, params.speed * t
        support, targets = np.zeros(len(feet), dtype=bool), np.zeros((len(feet), 3))
        for i, (f, nom) in enumerate(zip(feet, nominal, strict=True)):
            on_ground, xy, s = _foot_target(
                nom[:2] - centre, phases[f], beta, params.step_length, body_x, t_frac
            )
            x, y = (float(v) for v in start + heading @ xy)
            if (
                on_ground
            ):  # the sole's foothold, a ball foot's fitting it (legforce.stance.footholds)
                targets[i] = ball_foothold(surface, x, y, radii[i], drop=f in planar)
            else:
                arch = params.step_height * np.sin(np.pi * s)
                z = swing_sole_height(surface, x, y, arch, radii[i])
                # a planar leg's ball centre over (x, y): its frame origin in the leg's plane
                targets[i] = (
                    centred_swing_sole(surface, x, y, z, arch, radii[i])
                    if f in planar
                    else (x, y, z)
                )
            support[i] = on_ground
        base_xy = start + heading @ np.array([body_x - centre[0], -centre[1]])
        base = np.array([base_xy[0], base_xy[1], targets[support, 2].mean() + height])
        return support, targets, base

    n = params.instants * params.cycles
    times = np.arange(n) * period / params.instants
    support, targets, base = (np.array(a) for a in zip(*(at(t) for t in times), strict=True))
    rotation = np.repeat(R[None], n, 0)
    if motion is not None:
        remedy = "raise the duty factor" + (" or turn the body shift off" * (motion == "shift"))
        what = "body shift" if motion == "shift" else "tilt"
        check_all_support_phases(gait, phases, beta, what, remedy)
        plan = swings(phases, beta, period, float(times[-1]))
        q0 = robot.configuration(np.zeros(3), np.eye(3), robot.joint_angles(robot.q_stance))
        com_offset = R @ robot.center_of_mass(q0)  # from the base, level nominal stance [m]
        # a planar leg (legforce.stance.footholds.planar_feet) cannot follow a body shift across its
        # plane: then the body shifts along the heading, in the legs' planes
        across = np.array([1.0, 0.0]) if planar else np.array([0.0, 1.0])
        shifts, directions = _swing_shifts(
            plan, at, R, com_offset, params, motion == "shift", heading[:, 0], across
        )
        _log_per_swing(plan, times, "shift", [f"{np.round(d, 4).tolist()} m" for d in shifts])
        if motion == "shift":  # the base moves G^-1 times the centre of mass's shift
            base_shifts = np.linalg.solve(com_gain(robot, q0), shifts.T).T
            base = base + schedule(times, plan, base_shifts) @ R[:, :2].T
        else:
            com_height = height + float(com_offset @ R[:, 2])
            base, rotation = _tilted(
                plan, times, base, R, com_offset, com_height, shifts, directions, params
            )
    given = params.body_height is not None
    return GaitPlan(gait, tuple(feet), times, support, targets, base, rotation, given)


def com_gain(robot: RobotModel, q0: np.ndarray) -> np.ndarray:
    """(2, 2) plan-plane motion of the centre of mass per unit horizontal base translation
    with every foot held still, at the level nominal stance ``q0`` (base at the origin, its
    axes the world's): ``G = P (J_com,b - J_com,l J_f,l^+ J_f,b) P^T``, with ``J_f`` the
    stacked foot Jacobians (and a wheel foot's axle row,
    :func:`legforce.stance.placement._wheel_rows`,
    the axle kept level), ``b`` the base translation and ``l`` the leg joint columns, ``^+``
    the pseudo-inverse (the minimum-norm joint rates that keep the feet still, what the damped
    least-squares placement does to first order) and ``P`` the plan-plane projection.

    The base carries its bodies and the joints of no leg rigidly; the legs, whose feet stay,
    follow only in part, so ``G`` < 1 by about the legs' share of the mass (Centauro's legs
    are 46 % of it: ``G`` ~ 0.7). The waved gait shifts the base by ``G^-1`` times the
    centre-of-mass shift it plans, so that the centre of mass, not the base, reaches the margin.
    """
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q0)
    pin.framesForwardKinematics(model, data, q0)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    feet = np.vstack([pin.getFrameJacobian(model, data, f.frame_id, frame)[:3] for f in robot.feet])
    if any(f.wheel for f in robot.feet):  # and the wheels' axles kept level, as placement does
        up = np.tile(data.oMi[1].rotation[:, 2], (len(robot.feet), 1))
        feet = np.vstack([feet, _wheel_rows(robot, data, robot.foot_names, up, True)[1]])
    com = pin.jacobianCenterOfMass(model, data, q0)
    legs = np.zeros(model.nv, dtype=bool)
    for foot in robot.feet:
        for joint in foot.leg_joints:
            legs[model.joints[model.getJointId(joint)].idx_v] = True
    rotation = data.oMi[1].rotation  # the free-flyer's linear rates are in the base frame
    gain = np.zeros((2, 2))
    for k in range(2):
        v = np.zeros(model.nv)
        v[:3] = rotation.T @ np.eye(3)[k]
        v[legs] = -np.linalg.pinv(feet[:, legs]) @ (feet @ v)
        gain[:, k] = (com @ v)[:2]
    return gain


def _swing_shifts(
    plan: list[Swing],
    at: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]],
    R: np.ndarray,
    com_offset: np.ndarray,
    params: GaitParameters,
    lateral: bool,
    heading_xy: np.ndarray,
    across: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(swings, 2) plan-plane shift of the centre of mass that puts it ``shift_margin_m`` inside
    each swing's support polygon for the whole swing, and (swings, 2) the unit direction it
    must move (the shift's, else the inward normal of the nearest edge).

    ``lateral``: the shift is across the heading (the waved gait: the body keeps its speed and
    the centre of mass zig-zags), unless no lateral shift can do it; otherwise, and for the
    swinging gait, the smallest shift in any direction (across the tipping edge).
    ``heading_xy``: world x-y direction of the walk. ``across``: the plan-plane direction of
    the ``lateral`` shift (default ``(0, 1)``, across the heading; ``(1, 0)`` for robots with
    planar legs, which can move the body only in their planes).
    """
    across = np.array([0.0, 1.0]) if across is None else across
    plane = R[:, :2].T  # world -> plan coordinates perpendicular to gravity
    shifts, directions = [], []
    for swing in plan:
        middle = 0.5 * (swing.start_s + swing.end_s)
        support, targets, base = at(middle)
        ends = np.array([swing.start_s - middle, swing.end_s - middle])[:, None]
        travel = np.array([*heading_xy, 0.0])  # world direction of the walk
        com_path = base + com_offset + ends * params.speed * travel
        polygon, path = targets[support] @ plane.T, com_path @ plane.T
        shift = None
        if lateral:
            try:
                shift = minimal_shift(polygon, path, params.shift_margin_m, across)
            except InputError as exc:
                if across[0] != 0.0:  # planar legs: a shift off their planes is not reachable
                    raise InputError(
                        f"gait: {exc}; the robot's planar legs cannot follow a sideways shift "
                        "(--no-body-shift turns the shift off)"
                    ) from None
                log.info("%s; shifting the body in any direction instead", exc)
        if shift is None:
            shift = minimal_shift(polygon, path, params.shift_margin_m)
        norm = float(np.linalg.norm(shift))
        shifts.append(shift)
        directions.append(shift / norm if norm > 0 else critical_direction(polygon, path))
    return np.array(shifts), np.array(directions)


def _log_per_swing(plan: list[Swing], times: np.ndarray, what: str, texts: list[str]) -> None:
    """Log ``what`` of every swing that starts within the planned instants."""
    parts = [
        f"{'+'.join(s.feet)} at {s.start_s:.4g} s {text}"
        for s, text in zip(plan, texts, strict=True)
        if times[0] <= s.start_s <= times[-1]
    ]
    log.info("centre-of-mass %s per swing: %s", what, ", ".join(parts))


def _tilted(
    plan: list[Swing],
    times: np.ndarray,
    base: np.ndarray,
    R: np.ndarray,
    com_offset: np.ndarray,
    com_height_m: float,
    shifts: np.ndarray,
    directions: np.ndarray,
    params: GaitParameters,
) -> tuple[np.ndarray, np.ndarray]:
    """Base positions and rotations of the swinging gait: the level base path rocked about the
    ground point ``com_height_m`` below the nominal centre of mass (:func:`tilt_vector`)."""
    omegas = np.array(
        [
            R @ tilt_vector(shift, direction, com_height_m, params.swing_tilt_rad)
            for shift, direction in zip(shifts, directions, strict=True)
        ]
    )
    _log_per_swing(plan, times, "tilt", [f"{np.linalg.norm(w):.4f} rad" for w in omegas])
    tilted_base, rotation = np.empty_like(base), np.empty((len(times), 3, 3))
    for k, omega in enumerate(schedule(times, plan, omegas)):
        turn = pin.exp3(omega)
        pivot = base[k] + com_offset - com_height_m * R[:, 2]
        tilted_base[k] = pivot + turn @ (base[k] - pivot)
        rotation[k] = turn @ R
    return tilted_base, rotation
