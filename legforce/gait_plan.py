"""Gait plans: what each foot and the body do at every instant (seed 001, section 5).

A gait gives every foot a phase offset in the cycle and a duty factor ``beta`` (the fraction of
the cycle it supports). The body moves at constant speed ``v`` along its heading; over one cycle
of period ``T`` it advances the stride ``lambda = v T``, and each foot, while swinging for
``(1 - beta) T``, moves ``lambda`` ahead on a sine arch of height ``step_height``. A support
foot stays on its foothold, chosen so that the foot is at its nominal position at the middle of
its support phase. Footholds are projected vertically onto the terrain; the base stays level at
``body_height`` above the mean height of the support footholds; the legs reach their targets by
inverse kinematics through Pinocchio.

Gaits: ``tripod`` (hexapod), ``wave`` (hexapod, quadruped) and ``swinging`` (quadruped). The
seed's two remedies for a centre of mass that would leave the support triangle of a quadruped
(the maths in :mod:`legforce.gait_shift`):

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

The shift or tilt is planned from the centre of mass of the nominal stance carried rigidly by the
base: the plan ignores the legs' own motion (seed-math 2.5 takes the legs as light next to the
platform; the shipped quadruped's legs are a third of its mass), and the analysis measures the
true margin.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from legforce.errors import InputError, UnknownNameError
from legforce.gait_shift import (
    Swing,
    check_all_support_phases,
    critical_direction,
    minimal_shift,
    schedule,
    swings,
    tilt_vector,
)
from legforce.placement import feet_in_base, level_rotation
from legforce.robot.model import RobotModel
from legforce.terrain.surface import Surface

__all__ = ["GAITS", "GaitParameters", "GaitPlan", "gait_phases", "plan_gait"]

log = logging.getLogger(__name__)

#: Per gait: the phase offsets (fraction of the cycle at which each foot lifts off), for any
#: robot (``feet``) or per kind (``hexapod``, ``quadruped``); the default duty factor; the kinds
#: whose default is the body shift (``body_shift``); ``tilt``: the centre of mass is moved by
#: tilting the platform (the swinging gait), not by shifting it.
GAITS: dict[str, dict[str, object]] = {
    "tripod": {
        "feet": {"LF": 0.0, "RM": 0.0, "LH": 0.0, "RF": 0.5, "LM": 0.5, "RH": 0.5},
        "duty": 0.5,
    },
    "wave": {
        "hexapod": {"RH": 0.0, "RM": 1 / 6, "RF": 2 / 6, "LH": 3 / 6, "LM": 4 / 6, "LF": 5 / 6},
        "quadruped": {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75},
        "duty": 5 / 6,
        "body_shift": ("quadruped",),
    },
    "swinging": {
        "quadruped": {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75},
        "duty": 5 / 6,
        "tilt": True,
    },
}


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
        Base height above the mean support foothold [m] (default: the nominal stance height).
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
        if self.swing_tilt_rad is not None and not 0.0 <= self.swing_tilt_rad < np.pi / 2:
            raise InputError(
                f"gait: the swing tilt must be in [0, pi/2) rad, got {self.swing_tilt_rad}"
            )


def _kind(robot: RobotModel) -> str:
    return "hexapod" if len(robot.feet) == 6 else "quadruped" if len(robot.feet) == 4 else "-"


def gait_phases(robot: RobotModel, gait: str) -> tuple[dict[str, float], float]:
    """Lift-off phase of every foot and the default duty factor of ``gait`` for ``robot``.

    Raises
    ------
    UnknownNameError
        ``gait`` is not one of :data:`GAITS`.
    InputError
        The gait is not defined for this robot's feet (e.g. the swinging gait on a hexapod).
    """
    if gait not in GAITS:
        raise UnknownNameError(f"unknown gait {gait!r} (expected one of: {', '.join(GAITS)})")
    spec = GAITS[gait]
    kinds = [k for k in ("hexapod", "quadruped") if k in spec]
    if "feet" not in spec and _kind(robot) not in kinds:
        raise InputError(
            f"gait {gait} is defined for {' and '.join(kinds)} robots; robot {robot.name} has "
            f"{len(robot.feet)} feet"
        )
    table = spec.get("feet") or spec[_kind(robot)]
    feet = set(robot.foot_names)
    if not isinstance(table, dict) or set(table) != feet:
        raise InputError(
            f"gait {gait} is defined for feet {sorted(table) if isinstance(table, dict) else '-'}; "
            f"robot {robot.name} has {sorted(feet)}"
        )
    return dict(table), float(spec["duty"])  # type: ignore[arg-type]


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
    default = _kind(robot) in spec.get("body_shift", ())  # type: ignore[operator]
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
    period = params.step_length / params.speed
    R = level_rotation(surface.gravity)
    nominal = feet_in_base(robot, robot.q_stance) @ R.T
    centre = nominal[:, :2].mean(axis=0)
    height = params.body_height if params.body_height is not None else float(-nominal[:, 2].mean())
    feet = robot.foot_names

    def at(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Support mask, foot targets and level base position at time ``t`` [s]."""
        t_frac, body_x = (t / period) % 1.0, params.speed * t
        support, targets = np.zeros(len(feet), dtype=bool), np.zeros((len(feet), 3))
        for i, (f, nom) in enumerate(zip(feet, nominal, strict=True)):
            on_ground, xy, s = _foot_target(
                nom[:2] - centre, phases[f], beta, params.step_length, body_x, t_frac
            )
            z = surface.height(float(xy[0]), float(xy[1]))
            if not on_ground:
                z += params.step_height * np.sin(np.pi * s)
            support[i] = on_ground
            targets[i] = (xy[0], xy[1], z)
        base = np.array([body_x - centre[0], -centre[1], targets[support, 2].mean() + height])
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
        shifts, directions = _swing_shifts(plan, at, R, com_offset, params, motion == "shift")
        _log_per_swing(plan, times, "shift", [f"{np.round(d, 4).tolist()} m" for d in shifts])
        if motion == "shift":
            base = base + schedule(times, plan, shifts) @ R[:, :2].T
        else:
            com_height = height + float(com_offset @ R[:, 2])
            base, rotation = _tilted(
                plan, times, base, R, com_offset, com_height, shifts, directions, params
            )
    return GaitPlan(gait, tuple(feet), times, support, targets, base, rotation)


def _swing_shifts(
    plan: list[Swing],
    at: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]],
    R: np.ndarray,
    com_offset: np.ndarray,
    params: GaitParameters,
    lateral: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """(swings, 2) plan-plane shift of the centre of mass that puts it ``shift_margin_m`` inside
    each swing's support polygon for the whole swing, and (swings, 2) the unit direction it
    must move (the shift's, else the inward normal of the nearest edge).

    ``lateral``: the shift is across the heading (the waved gait: the body keeps its speed and
    the centre of mass zig-zags), unless no lateral shift can do it; otherwise, and for the
    swinging gait, the smallest shift in any direction (across the tipping edge).
    """
    plane = R[:, :2].T  # world -> plan coordinates perpendicular to gravity
    shifts, directions = [], []
    for swing in plan:
        middle = 0.5 * (swing.start_s + swing.end_s)
        support, targets, base = at(middle)
        ends = np.array([swing.start_s - middle, swing.end_s - middle])[:, None]
        com_path = base + com_offset + ends * params.speed * np.array([1.0, 0.0, 0.0])
        polygon, path = targets[support] @ plane.T, com_path @ plane.T
        shift = None
        if lateral:
            try:
                shift = minimal_shift(polygon, path, params.shift_margin_m, np.array([0.0, 1.0]))
            except InputError as exc:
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
