"""Periodic gaits and the gait-cycle analysis (seed 001, section 5).

A gait gives every foot a phase offset in the cycle and a duty factor ``beta`` (the fraction of
the cycle it supports). The body moves at constant speed ``v`` along its heading; over one cycle
of period ``T`` it advances the stride ``lambda = v T``, and each foot, while swinging for
``(1 - beta) T``, moves ``lambda`` ahead on a sine arch of height ``step_height``. A support
foot stays on its foothold, chosen so that the foot is at its nominal position at the middle of
its support phase. Footholds are projected vertically onto the terrain; the base stays level at
``body_height`` above the mean height of the support footholds; the legs reach their targets by
inverse kinematics through Pinocchio.

At each instant: the support set, the placement, the force distribution (any method), the
stability margins and the joint torques, with flags where the centre of mass leaves the support
polygon, a foot would slip, a joint-torque limit is exceeded or a foot cannot reach.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from legforce.errors import (
    InputError,
    LegforceError,
    PlacementError,
    ReachError,
    UnknownNameError,
)
from legforce.forces import solve
from legforce.placement import Placement, feet_in_base, level_rotation, place_feet
from legforce.progress import Progress, no_progress
from legforce.robot.model import RobotModel
from legforce.stability import stance_stability
from legforce.terrain.surface import Surface

__all__ = [
    "GAITS",
    "GaitInstant",
    "GaitParameters",
    "GaitPlan",
    "analyse_gait",
    "analyse_instant",
    "analyse_plan",
    "gait_phases",
    "instant_flags",
    "plan_gait",
    "torque_ratio",
    "write_gait_report",
]

log = logging.getLogger(__name__)

#: phase offsets (fraction of the cycle at which each foot lifts off) and default duty factor
GAITS: dict[str, dict[str, object]] = {
    "tripod": {
        "feet": {"LF": 0.0, "RM": 0.0, "LH": 0.0, "RF": 0.5, "LM": 0.5, "RH": 0.5},
        "duty": 0.5,
    },
    "wave": {
        "hexapod": {"RH": 0.0, "RM": 1 / 6, "RF": 2 / 6, "LH": 3 / 6, "LM": 4 / 6, "LF": 5 / 6},
        "quadruped": {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75},
        "duty": 5 / 6,
    },
}


@dataclass(frozen=True)
class GaitParameters:
    """Step length (the stride) [m], step height [m], duty factor, speed [m/s], body height [m]
    above the mean support foothold (default: the nominal stance height), instants per cycle."""

    step_length: float = 0.10
    step_height: float = 0.04
    duty: float | None = None
    speed: float = 0.05
    body_height: float | None = None
    instants: int = 48
    cycles: int = 1

    def __post_init__(self) -> None:
        for name in ("step_length", "step_height", "speed"):
            if not getattr(self, name) > 0:
                raise InputError(f"gait: {name} must be positive, got {getattr(self, name)}")
        if self.duty is not None and not 0.5 <= self.duty < 1.0:
            raise InputError(f"gait: the duty factor must be in [0.5, 1), got {self.duty}")
        if self.instants < 4 or self.cycles < 1:
            raise InputError("gait: need at least 4 instants per cycle and 1 cycle")


def gait_phases(robot: RobotModel, gait: str) -> tuple[dict[str, float], float]:
    """Lift-off phase of every foot and the default duty factor of ``gait`` for ``robot``."""
    if gait not in GAITS:
        raise UnknownNameError(f"unknown gait {gait!r} (expected one of: {', '.join(GAITS)})")
    spec = GAITS[gait]
    table = spec.get("feet") or spec.get("hexapod" if len(robot.feet) == 6 else "quadruped")
    feet = set(robot.foot_names)
    if not isinstance(table, dict) or set(table) != feet:
        raise InputError(
            f"gait {gait} is defined for feet {sorted(table) if isinstance(table, dict) else '-'}; "
            f"robot {robot.name} has {sorted(feet)}"
        )
    return dict(table), float(spec["duty"])  # type: ignore[arg-type]


@dataclass(frozen=True)
class GaitInstant:
    """One instant of the cycle."""

    time: float
    support: tuple[str, ...]
    placement: Placement | None
    ssm: float
    energy: float
    normal: dict[str, float]
    slip: dict[str, bool]
    max_torque_ratio: float
    residual: float
    flags: tuple[str, ...] = field(default=())
    joint_torques: dict[str, float] = field(default_factory=dict)  # [N m], by joint name

    def to_row(self) -> dict[str, object]:
        com = (
            self.placement.robot.center_of_mass(self.placement.q).tolist()
            if self.placement is not None
            else None
        )
        return {
            "time": self.time,
            "support": list(self.support),
            "com": com,
            "ssm": self.ssm,
            "energy": self.energy,
            "normal": self.normal,
            "slip": self.slip,
            "max_torque_ratio": self.max_torque_ratio,
            "joint_torques": self.joint_torques,
            "equilibrium_residual": self.residual,
            "flags": list(self.flags),
        }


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


def _failed(
    t: float, support: list[str], placement: Placement | None, flags: list[str]
) -> GaitInstant:
    return GaitInstant(
        t, tuple(support), placement, np.nan, np.nan, {}, {}, np.nan, np.nan, tuple(flags)
    )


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
    """Support sets, foot targets and base positions over ``cycles`` cycles (module docstring)."""
    params = parameters or GaitParameters()
    phases, default_duty = gait_phases(robot, gait)
    beta = params.duty if params.duty is not None else default_duty
    period = params.step_length / params.speed
    R = level_rotation(surface.gravity)
    nominal = feet_in_base(robot, robot.q_stance) @ R.T
    centre = nominal[:, :2].mean(axis=0)
    height = params.body_height if params.body_height is not None else float(-nominal[:, 2].mean())
    n = params.instants * params.cycles
    feet = robot.foot_names
    times = np.arange(n) * period / params.instants
    support = np.zeros((n, len(feet)), dtype=bool)
    targets = np.zeros((n, len(feet), 3))
    base = np.zeros((n, 3))
    for k, t in enumerate(times):
        t_frac = (t / period) % 1.0
        body_x = params.speed * t
        for i, (f, nom) in enumerate(zip(feet, nominal, strict=True)):
            on_ground, xy, s = _foot_target(
                nom[:2] - centre, phases[f], beta, params.step_length, body_x, t_frac
            )
            z = surface.height(float(xy[0]), float(xy[1]))
            if not on_ground:
                z += params.step_height * np.sin(np.pi * s)
            support[k, i] = on_ground
            targets[k, i] = (xy[0], xy[1], z)
        base[k] = (body_x - centre[0], -centre[1], targets[k, support[k], 2].mean() + height)
    return GaitPlan(gait, tuple(feet), times, support, targets, base, np.repeat(R[None], n, 0))


def analyse_gait(
    robot: RobotModel,
    surface: Surface,
    gait: str,
    parameters: GaitParameters | None = None,
    method: str = "flexibility",
    strict_reach: bool = True,
    progress: Progress | None = None,
    batched: bool = True,
) -> list[GaitInstant]:
    """Plan ``cycles`` gait cycles (:func:`plan_gait`) and analyse every instant
    (:func:`analyse_plan`)."""
    plan = plan_gait(robot, surface, gait, parameters)
    return analyse_plan(robot, surface, plan, method, strict_reach, progress, batched)


def analyse_plan(
    robot: RobotModel,
    surface: Surface,
    plan: GaitPlan,
    method: str = "flexibility",
    strict_reach: bool = True,
    progress: Progress | None = None,
    batched: bool = True,
) -> list[GaitInstant]:
    """Placement, forces, margins and torques at every instant of ``plan``.

    Parameters
    ----------
    method
        Force method (:data:`legforce.forces.METHODS`).
    strict_reach
        Raise when a foot cannot reach (else flag the instant).
    progress
        ``progress(done, total)`` as instants are analysed (e.g.
        :func:`legforce.progress.terminal_progress`).
    batched
        Analyse the instants together (:mod:`legforce.gait_batch`) where the method and the
        robot allow it (the flexibility method, legs of revolute joints with beam sections, the
        plan's feet in the robot's order); the results equal those of the one-instant-at-a-time
        path (``batched=False``) to rounding.

    Raises
    ------
    ReachError
        With ``strict_reach``, a foot cannot reach its target at some instant: the step is too
        long (or the body too high) for the legs; names the leg, the gap and the time. Without
        it, such instants are flagged.
    """
    report = progress or no_progress
    if batched and method == "flexibility":
        from legforce.gait_batch import analyse_batched, batch_model

        model = batch_model(robot)
        if model is not None and plan.foot_names == robot.foot_names:
            return analyse_batched(model, surface, plan, strict_reach, report)
    instants: list[GaitInstant] = []
    angles = None
    for k in range(len(plan.times_s)):
        instant, q = analyse_instant(robot, surface, plan, k, angles, method, strict_reach)
        instants.append(instant)
        if q is not None:
            angles = robot.joint_angles(q)
        report(k + 1, len(plan.times_s))
    return instants


def analyse_instant(
    robot: RobotModel,
    surface: Surface,
    plan: GaitPlan,
    k: int,
    joint_angles: dict[str, float] | None,
    method: str = "flexibility",
    strict_reach: bool = True,
) -> tuple[GaitInstant, np.ndarray | None]:
    """Instant ``k`` of ``plan`` on its own: the legs start from ``joint_angles`` (those of the
    last placed instant; ``None``: the stance). Returns the instant and its configuration
    (``None`` when the feet could not be placed)."""
    t = float(plan.times_s[k])
    support = plan.support_names(k)
    targets = dict(zip(plan.foot_names, plan.targets_world_m[k], strict=True))
    q = robot.configuration(plan.base_world_m[k], plan.base_rotation[k], joint_angles)
    where = f"at t = {t:.4g} s of the {plan.gait} gait (step too long or body too high)"
    try:
        placement = place_feet(robot, surface, targets, support, q)
    except ReachError as exc:
        if strict_reach:
            raise ReachError(exc.foot, exc.gap_m, where) from None
        return _failed(t, support, None, [str(exc)]), None
    except PlacementError as exc:  # a joint outside its limits
        if strict_reach:
            raise PlacementError(f"{where}: {exc}") from None
        return _failed(t, support, None, [str(exc)]), None
    try:
        solution = solve(placement, method)
        report = stance_stability(placement)
    except LegforceError as exc:
        return _failed(t, support, placement, [str(exc)]), placement.q
    ssm = report.margins["ssm"].value
    slips = {f.name: f.slip for f in solution.feet}
    ratio = torque_ratio(robot, solution.joint_torques)
    instant = GaitInstant(
        t, tuple(support), placement, ssm, report.margins["energy"].value,
        {f.name: f.N for f in solution.feet}, slips, ratio, solution.residual.relative,
        tuple(instant_flags(ssm, slips, ratio)), dict(solution.joint_torques),
    )  # fmt: skip
    return instant, placement.q


def torque_ratio(robot: RobotModel, joint_torques: dict[str, float]) -> float:
    """Largest ``|tau| / limit`` over the joints with a torque limit (0 without any)."""
    ratios = [abs(joint_torques[n]) / lim for n, lim in robot.effort_limits.items()]
    return max(ratios) if ratios else 0.0


def instant_flags(ssm: float, slips: dict[str, bool], ratio: float) -> list[str]:
    """Flags of an analysed instant: margin below zero, slipping feet, a torque over its limit."""
    flags = []
    if ssm < 0:
        flags.append(f"centre of mass outside the support polygon (margin {ssm:.4g} m)")
    flags += [f"foot {n} slips" for n, s_ in slips.items() if s_]
    if ratio > 1.0:
        flags.append(f"joint torque {ratio:.3g} x its limit")
    return flags


def write_gait_report(instants: list[GaitInstant], folder, robot: RobotModel) -> list:
    """``gait.json``, ``gait.csv`` and plots (normal forces, margin, torque use, top view)."""
    import csv
    import io
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from legforce.io import save_figure_atomic, to_json, write_atomic

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rows = [i.to_row() for i in instants]
    write_atomic(folder / "gait.json", to_json(rows))
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    feet = robot.foot_names
    writer.writerow(["time", "support", "ssm_m", "energy_J", *(f"N_{f}" for f in feet),
                     "max_torque_ratio", "flags"])  # fmt: skip
    for i in instants:
        writer.writerow([f"{i.time:.6g}", "+".join(i.support), f"{i.ssm:.6g}", f"{i.energy:.6g}",
                         *(f"{i.normal.get(f, 0.0):.6g}" for f in feet),
                         f"{i.max_torque_ratio:.6g}",
                         "; ".join(i.flags)])  # fmt: skip
    write_atomic(folder / "gait.csv", buffer.getvalue())
    times = np.array([i.time for i in instants])
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for f in feet:
        axes[0].plot(times, [i.normal.get(f, 0.0) for i in instants], label=f)
    axes[0].set_ylabel("normal force [N]")
    axes[0].legend(fontsize=7, ncol=len(feet))
    axes[1].plot(times, [i.ssm for i in instants], color="k")
    axes[1].axhline(0, color="tab:red", lw=1)
    axes[1].set_ylabel("stability margin [m]")
    axes[2].plot(times, [i.max_torque_ratio for i in instants], color="tab:purple")
    axes[2].axhline(1, color="tab:red", lw=1)
    axes[2].set_ylabel("|tau| / limit (max)")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    save_figure_atomic(fig, folder / "gait_time_series.png")
    fig, ax = plt.subplots(figsize=(8, 4))
    com_path = np.array([r["com"][:2] for r in rows if r["com"] is not None])
    for i in instants[:: max(1, len(instants) // 8)]:
        if i.placement is None:
            continue
        pts = np.array([c.position[:2] for c in i.placement.support_contacts])
        centre = pts.mean(axis=0)
        order = np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
        ring = pts[np.append(order, order[0])]
        ax.plot(ring[:, 0], ring[:, 1], lw=0.8, alpha=0.7)
    if len(com_path):
        ax.plot(com_path[:, 0], com_path[:, 1], "k.-", ms=2, label="centre of mass")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("support polygons and centre-of-mass path (top view)")
    ax.legend(fontsize=8)
    save_figure_atomic(fig, folder / "gait_top_view.png")
    return [
        folder / n for n in ("gait.json", "gait.csv", "gait_time_series.png", "gait_top_view.png")
    ]
