"""Gait-cycle analysis (seed 001, section 5; seed-math 2.5).

A gait plan (:mod:`legforce.gait_plan`: the tripod, wave and swinging gaits, the waved gait's
body shift) says what each foot and the body do at every instant. At each instant the analysis
gives the support set, the placement (the legs reach their targets by inverse kinematics through
Pinocchio, the base where the plan puts it), the force distribution (any method), the stability
margins, the joint torques and the legs' worst utilisation (:mod:`legforce.beams.utilisation`:
the largest von Mises stress over allowable of the support legs' segments with a section, and
which segment), with flags where the centre of mass leaves the support polygon, a foot would
slip, a joint-torque limit or a segment's allowable stress is exceeded or a foot cannot reach.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from legforce.beams.utilisation import worst_segment
from legforce.errors import LegforceError, PlacementError, ReachError
from legforce.forces import solve
from legforce.gait_plan import GAITS, GaitParameters, GaitPlan, gait_phases, plan_gait
from legforce.io import finite_or_none
from legforce.joint_loads import JointLoadEnvelope, JointLoads, joint_load_envelope
from legforce.placement import Placement, place_feet
from legforce.progress import Progress, no_progress
from legforce.robot.model import RobotModel
from legforce.stability import stance_stability
from legforce.structure import StanceStructure, build_structure
from legforce.terrain.surface import Surface

__all__ = [
    "GAITS",
    "GaitInstant",
    "GaitParameters",
    "GaitPlan",
    "analyse_gait",
    "analyse_instant",
    "analyse_plan",
    "gait_csv",
    "gait_joint_load_envelope",
    "gait_phases",
    "gait_summary",
    "instant_flags",
    "plan_gait",
    "pose_of",
    "torque_ratio",
    "worst_instant",
    "write_gait_report",
]

log = logging.getLogger(__name__)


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
    com_world_m: tuple[float, float, float] | None = None  # centre of mass, when known
    #: largest sigma_vm / allowable over the support legs' segments (None: no section, or the
    #: instant failed) and that segment, "<foot>.<segment>"
    utilisation: float | None = None
    critical_segment: str | None = None
    #: why the instant could not be analysed (``None``: it was); its numbers are then NaN here,
    #: ``null`` in gait.json and empty cells in gait.csv
    failure: str | None = None
    #: contact force of every support foot, world [N]
    forces_world_N: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    #: what every joint transmits (:mod:`legforce.joint_loads`; empty for a failed instant);
    #: gait.json carries their envelope, not each instant's
    joint_loads: JointLoads = field(default_factory=JointLoads)

    def center_of_mass(self) -> np.ndarray | None:
        """(3,) centre of mass, world [m]: the one carried, else Pinocchio's at the placement
        (``None`` for an instant that was not placed)."""
        if self.com_world_m is not None:
            return np.array(self.com_world_m, dtype=float)
        if self.placement is not None:
            return self.placement.robot.center_of_mass(self.placement.q)
        return None

    def to_row(self) -> dict[str, object]:
        """The instant as gait.json writes it: SI units, ``null`` for every number it lacks
        (a failed instant, no section), the base pose and configuration where it was placed."""
        com = self.center_of_mass()
        return {
            "time": self.time,
            "status": "failed" if self.failure else "ok",
            "failure": self.failure,
            "support": list(self.support),
            "com": None if com is None else com.tolist(),
            "ssm": finite_or_none(self.ssm),
            "energy": finite_or_none(self.energy),
            "normal": {k: finite_or_none(v) for k, v in self.normal.items()},
            "slip": self.slip,
            "max_torque_ratio": finite_or_none(self.max_torque_ratio),
            "joint_torques": {k: finite_or_none(v) for k, v in self.joint_torques.items()},
            "equilibrium_residual": finite_or_none(self.residual),
            "utilisation": self.utilisation,
            "critical_segment": self.critical_segment,
            "flags": list(self.flags),
            "pose": None if self.placement is None else pose_of(self.placement),
            "forces_world_N": {k: list(v) for k, v in self.forces_world_N.items()},
        }


def pose_of(placement: Placement) -> dict[str, object]:
    """The placement's pose, enough to re-place it (world frame, SI units): the base position
    [m], its orientation (quaternion ``x, y, z, w``, Pinocchio's order, and the rotation matrix,
    world from base), the joint angles by name [rad], Pinocchio's whole configuration ``q``
    (its ``nq`` entries: base position, quaternion, then the joints in ``joint_names`` order)
    and every foot point [m] and whether it supports."""
    robot, q = placement.robot, np.asarray(placement.q, dtype=float)
    position, rotation = robot.base_pose(q)
    return {
        "base_position_m": position.tolist(),
        "base_quaternion_xyzw": q[3:7].tolist(),
        "base_rotation": rotation.tolist(),
        "joint_angles_rad": robot.joint_angles(q),
        "q": q.tolist(),
        "feet_world_m": {f.name: np.asarray(f.position).tolist() for f in placement.feet},
    }


def _failed(t: float, support: list[str], placement: Placement | None, reason: str) -> GaitInstant:
    """An instant that could not be placed or solved: no numbers, the reason as its flag."""
    log.info("gait instant at t = %.4g s failed: %s", t, reason)
    return GaitInstant(
        t, tuple(support), placement, np.nan, np.nan, {}, {}, np.nan, np.nan,
        (f"failed: {reason}",), failure=reason,
    )  # fmt: skip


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
    causes = (
        "step too long, body too high or tilt too large"
        if plan.gait == "swinging"
        else ("step too long or body too high")
    )
    when = f"at t = {t:.4g} s of the {plan.gait} gait"
    try:
        placement = place_feet(robot, surface, targets, support, q, not plan.height_given)
    except ReachError as exc:  # the legs are too short for the step: its usual causes
        if strict_reach:
            raise ReachError(exc.foot, exc.gap_m, f"{when} ({causes})") from None
        return _failed(t, support, None, str(exc)), None
    except PlacementError as exc:  # a joint limit: the error names the joint, not a cause
        if strict_reach:
            raise PlacementError(f"{when}: {exc}") from None
        return _failed(t, support, None, str(exc)), None
    try:
        structure = _structure(placement, method)
        solution = solve(placement, method, structure=structure)
        report = stance_stability(placement)
    except (LegforceError, np.linalg.LinAlgError) as exc:  # the method cannot answer here
        return _failed(t, support, placement, f"{method} method: {exc}"), placement.q
    worst = _worst_segment(structure, solution)
    ssm = report.margins["ssm"].value
    slips = {f.name: f.slip for f in solution.feet}
    lifts = {f.name: f.lift_off for f in solution.feet}
    ratio = torque_ratio(robot, solution.joint_torques)
    utilisation, critical = (None, None) if worst is None else worst
    instant = GaitInstant(
        t, tuple(support), placement, ssm, report.margins["energy"].value,
        {f.name: f.N for f in solution.feet}, slips, ratio, solution.residual.relative,
        tuple(instant_flags(ssm, slips, ratio, lifts, (utilisation, critical))),
        dict(solution.joint_torques), utilisation=utilisation, critical_segment=critical,
        forces_world_N={n: tuple(map(float, f)) for n, f in solution.forces_world_by_foot.items()},
        joint_loads=solution.joint_loads,
    )  # fmt: skip
    return instant, placement.q


def _structure(placement: Placement, method: str) -> StanceStructure | None:
    """The stance's structure, built once for the force method and the utilisation: for the
    elastic methods (their errors are theirs), else where a support leg has a stressed section
    (``None`` when it cannot be built: no utilisation)."""
    if method in ("flexibility", "stiffness"):
        return build_structure(placement)
    robot = placement.robot
    stressed = any(
        s.beam_section() is not None
        for c in placement.support_contacts
        for s in robot.foot(c.name).sections
    )
    if not stressed:
        return None
    try:
        return build_structure(placement)
    except LegforceError as exc:
        log.debug("no structure for the utilisation: %s", exc)
        return None


def _worst_segment(structure: StanceStructure | None, solution) -> tuple[float, str] | None:
    """The largest utilisation of the support segments under ``solution``'s forces and its
    segment (``None`` without a structure or a stressed section)."""
    if structure is None:
        return None
    return worst_segment(structure, solution.forces_world_by_foot)


def torque_ratio(robot: RobotModel, joint_torques: dict[str, float]) -> float:
    """Largest ``|tau| / limit`` over the joints with a torque limit (0 without any)."""
    ratios = [abs(joint_torques[n]) / lim for n, lim in robot.effort_limits.items()]
    return max(ratios) if ratios else 0.0


def instant_flags(
    ssm: float,
    slips: dict[str, bool],
    ratio: float,
    lift_offs: dict[str, bool] | None = None,
    utilisation: tuple[float | None, str | None] = (None, None),
) -> list[str]:
    """Flags of an analysed instant: margin below zero, feet in tension ("foot X lifts off",
    :attr:`legforce.forces.FootForce.lift_off`), slipping feet ("foot X slips"), a torque over
    its limit, a segment over its allowable stress (``utilisation``: the worst utilisation and
    its segment)."""
    flags = []
    if ssm < 0:
        flags.append(f"centre of mass outside the support polygon (margin {ssm:.4g} m)")
    flags += [f"foot {n} lifts off" for n, lifts in (lift_offs or {}).items() if lifts]
    flags += [f"foot {n} slips" for n, s_ in slips.items() if s_]
    if ratio > 1.0:
        flags.append(f"joint torque {ratio:.3g} x its limit")
    worst, segment = utilisation
    if worst is not None and worst > 1.0:
        flags.append(f"segment {segment} at {worst:.3g} x its allowable stress")
    return flags


def worst_instant(instants: list[GaitInstant]) -> GaitInstant | None:
    """The instant of the largest utilisation (the first of equals; ``None``: no instant has
    one, e.g. no leg section given by shape)."""
    rated = [i for i in instants if i.utilisation is not None]
    return max(rated, key=lambda i: i.utilisation) if rated else None  # type: ignore[arg-type,return-value]


#: Units of gait.json (its "units" entry).
GAIT_UNITS = {
    "time": "s",
    "length": "m (positions world frame, z up against gravity)",
    "angle": "rad",
    "force": "N (forces_world_N: world frame, on the foot from the terrain)",
    "torque": "N m",
    "energy": "J",
    "base_quaternion_xyzw": "x, y, z, w (Pinocchio's order), world from base",
    "q": "Pinocchio configuration: base position [m], quaternion, joint angles [rad]",
}


def gait_summary(instants: list[GaitInstant]) -> dict[str, object]:
    """Counts of the instants: all, analysed, failed (with the first failure's time and reason)
    and flagged (a failed instant counts as flagged)."""
    failed = [i for i in instants if i.failure]
    first = failed[0] if failed else None
    return {
        "instants": len(instants),
        "analysed": len(instants) - len(failed),
        "failed": len(failed),
        "flagged": sum(bool(i.flags) for i in instants),
        "first_failure": None if first is None else {"time": first.time, "reason": first.failure},
    }


def gait_joint_load_envelope(instants: list[GaitInstant]) -> list[JointLoadEnvelope]:
    """Per joint, its largest axial, radial, tilting and torque load over the analysed instants
    and where each occurs (:func:`legforce.joint_loads.joint_load_envelope`)."""
    return joint_load_envelope([i.time for i in instants], [i.joint_loads for i in instants])


def write_gait_report(
    instants: list[GaitInstant],
    folder,
    robot: RobotModel,
    *,
    title: str | None = None,
    header: dict[str, object] | None = None,
) -> list:
    """``gait.json``, ``gait.csv`` (with every joint torque, ``tau_<joint>_Nm``, and the worst
    ``utilisation`` and its ``critical_segment``) and plots:
    normal forces, margin and torque use against time, the top view, and the joint torques
    (one panel per leg, effort limits dashed). Every file is written atomically.

    ``gait.json`` is one object: ``units``, ``robot`` (name, source, feet, joints, mass),
    ``header``'s entries (the CLI adds the terrain, gait, method, parameters and lift-off
    phases), ``summary`` (:func:`gait_summary`), ``joint_load_envelope``
    (:func:`gait_joint_load_envelope`) and ``instants`` (:meth:`GaitInstant.to_row`:
    each with its status, failure reason, numbers, flags, and pose). A failed instant has
    ``null`` numbers in gait.json and empty cells in gait.csv.

    ``title`` heads every plot (e.g. ``"hexapod on wavy: tripod gait, flexibility method"``);
    by default the robot's name and the terrain's (from the first placed instant)."""
    from pathlib import Path

    from legforce.io import save_figure_atomic, to_json, write_atomic

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    document = {
        "units": GAIT_UNITS,
        "robot": {
            "name": robot.name,
            "source": robot.source,
            "feet": list(robot.foot_names),
            "joints": list(robot.joint_names),
            "mass_kg": float(robot.mass),
        },
        **(header or {}),
        "summary": gait_summary(instants),
        "joint_load_envelope": [e.to_dict() for e in gait_joint_load_envelope(instants)],
        "instants": [i.to_row() for i in instants],
    }
    write_atomic(folder / "gait.json", to_json(document))
    write_atomic(folder / "gait.csv", gait_csv(instants, robot))
    names = ["gait.json", "gait.csv"]
    for name, fig in gait_figures(instants, robot, title).items():
        save_figure_atomic(fig, folder / name)
        names.append(name)
    return [folder / n for n in names]


def gait_csv(instants: list[GaitInstant], robot: RobotModel) -> str:
    """gait.csv's text: one row per instant, units in the column names; a number an instant
    does not have (a failed instant, no section) is an empty cell, never NaN."""
    from legforce.text import csv_text

    def cell(value: float | None) -> str:
        return "" if value is None or not np.isfinite(value) else f"{value:.6g}"

    feet = robot.foot_names
    joints = robot.joint_names
    rows: list[list[object]] = [["time", "support", "ssm_m", "energy_J", *(f"N_{f}" for f in feet),
                                 "max_torque_ratio", *(f"tau_{j}_Nm" for j in joints),
                                 "utilisation", "critical_segment", "status", "flags"]]  # fmt: skip
    for i in instants:
        ok = not i.failure
        normals = [cell(i.normal.get(f, 0.0) if ok else None) for f in feet]
        torques = [cell(i.joint_torques.get(j)) for j in joints]
        rows.append([f"{i.time:.6g}", "+".join(i.support), cell(i.ssm), cell(i.energy),
                     *normals, cell(i.max_torque_ratio), *torques, cell(i.utilisation),
                     i.critical_segment or "", "failed" if i.failure else "ok",
                     "; ".join(i.flags)])  # fmt: skip
    return csv_text(rows)


_TORQUE_PLOT = "gait_joint_torques.png"


def gait_title(instants: list[GaitInstant], robot: RobotModel) -> str:
    """``"<robot> on <terrain>"``, the terrain from the first placed instant (if any)."""
    terrain = next((i.placement.surface.name for i in instants if i.placement is not None), None)
    return robot.name if terrain is None else f"{robot.name} on {terrain}"


def gait_figures(
    instants: list[GaitInstant], robot: RobotModel, title: str | None = None
) -> dict[str, object]:
    """The gait report's matplotlib figures by file name (``gait_time_series.png``,
    ``gait_top_view.png``, ``gait_joint_torques.png``), headed by ``title`` (default
    :func:`gait_title`); the caller saves or closes them."""
    from legforce.plotting import pyplot

    plt = pyplot()
    title = title or gait_title(instants, robot)
    return {
        "gait_time_series.png": _time_series_figure(plt, instants, robot, title),
        "gait_top_view.png": _top_view_figure(plt, instants, title),
        _TORQUE_PLOT: _joint_torque_figure(plt, instants, robot, title),
    }


def _time_series_figure(plt, instants: list[GaitInstant], robot: RobotModel, title: str):
    """Normal force of every foot, the static stability margin and the largest torque use
    against time; each panel's key beside it."""
    from legforce.plotting import legend_outside

    times = np.array([i.time for i in instants])
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, layout="constrained")
    for f in robot.foot_names:
        normal = [np.nan if i.failure else i.normal.get(f, 0.0) for i in instants]
        axes[0].plot(times, normal, label=f)
    _shade_failures(axes, instants)
    axes[0].set_ylabel("normal force [N]")
    legend_outside(axes[0], title="foot", title_fontsize=8)
    axes[1].plot(times, [i.ssm for i in instants], color="k", label="static stability margin")
    axes[1].axhline(0, color="tab:red", lw=1, label="0: centre of mass on the polygon edge")
    axes[1].set_ylabel("stability margin [m]")
    legend_outside(axes[1])
    limited = bool(robot.effort_limits)
    use_label = "largest |tau| / effort limit" if limited else "no effort limits in the model"
    axes[2].plot(times, [i.max_torque_ratio for i in instants], color="tab:purple", label=use_label)
    axes[2].axhline(1, color="tab:red", lw=1, label="1: a joint at its effort limit")
    axes[2].set_ylabel("torque use |tau| / limit [-]")
    axes[2].set_xlabel("time [s]")
    legend_outside(axes[2])
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{title}\nnormal forces, stability margin and torque use", fontsize=10)
    return fig


def _shade_failures(axes, instants: list[GaitInstant]) -> None:
    """Grey bands over the failed instants (half a sample either side), keyed once per panel."""
    times = np.array([i.time for i in instants])
    failed = np.array([bool(i.failure) for i in instants])
    if not failed.any():
        return
    half = 0.5 * float(np.min(np.diff(times))) if len(times) > 1 else 0.5
    for ax in axes:
        for k, t in enumerate(times[failed]):
            label = "failed instant (reason in gait.json)" if k == 0 else None
            ax.axvspan(t - half, t + half, color="0.85", lw=0, zorder=0, label=label)


def _top_view_figure(plt, instants: list[GaitInstant], title: str):
    """Each support polygon (up to 12) coloured by the time it starts (with a colour bar), the
    centre of mass at those times in the same colours, its whole path and the footholds."""
    from matplotlib.lines import Line2D

    from legforce.plotting import legend_outside

    fig, ax = plt.subplots(figsize=(9, 5), layout="constrained")
    placed = [i for i in instants if i.placement is not None]
    times = np.array([i.time for i in instants])
    cmap = plt.get_cmap("viridis")
    first_s, last_s = (float(times.min()), float(times.max())) if len(times) else (0.0, 1.0)
    norm = plt.Normalize(first_s, last_s if last_s > first_s else first_s + 1.0)
    footholds: list[np.ndarray] = []
    drawn_com = []
    for i in placed:
        footholds += [c.position[:2] for c in i.placement.support_contacts]  # type: ignore[union-attr]
    com_xy = {id(i): _com_xy(i) for i in instants}  # each asked once (Pinocchio when not carried)
    for i, pts in _distinct_support_polygons(placed):
        centre = pts.mean(axis=0)
        order = np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
        ring = pts[np.append(order, order[0])]
        ax.plot(ring[:, 0], ring[:, 1], lw=1.2, alpha=0.85, color=cmap(norm(i.time)))
        com = com_xy[id(i)]
        if com is not None:
            drawn_com.append((i.time, com))
    com_path = np.array([c for c in com_xy.values() if c is not None])
    if len(com_path):
        ax.plot(com_path[:, 0], com_path[:, 1], "k-", lw=1, label="centre of mass path")
    if drawn_com:
        xy = np.array([c for _, c in drawn_com])
        at_polygons = "centre of mass at a polygon's time"
        ax.scatter(xy[:, 0], xy[:, 1], c=[t for t, _ in drawn_com], cmap=cmap, norm=norm, s=30,
                   edgecolors="k", zorder=3, label=at_polygons)  # fmt: skip
    if footholds:
        unique = np.unique(np.round(np.array(footholds), 6), axis=0)
        ax.scatter(unique[:, 0], unique[:, 1], marker="s", s=22, facecolors="none",
                   edgecolors="0.3", label="footholds", zorder=2)  # fmt: skip
    colour_bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.8)
    colour_bar.set_label("time [s]")
    handles, labels = ax.get_legend_handles_labels()
    handles.insert(0, Line2D([], [], color=cmap(0.5), lw=1.2))
    labels.insert(0, "support polygon (colour: time it starts)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.set_title(f"{title}\nsupport polygons and centre-of-mass path (top view)", fontsize=10)
    legend_outside(ax, side="below", handles=handles, labels=labels, ncol=2)
    return fig


def _distinct_support_polygons(
    placed: list[GaitInstant], most: int = 12
) -> list[tuple[GaitInstant, np.ndarray]]:
    """Each support polygon (its x-y corners [m]) at the first instant it holds, in time order;
    thinned evenly to ``most`` polygons (an instant repeating the last polygon adds none)."""
    out: list[tuple[GaitInstant, np.ndarray]] = []
    last = None
    for i in placed:
        pts = np.array([c.position[:2] for c in i.placement.support_contacts])  # type: ignore[union-attr]
        key = tuple(map(tuple, np.round(pts, 6)))
        if key != last:
            out.append((i, pts))
            last = key
    if len(out) > most:
        out = [out[k] for k in np.linspace(0, len(out) - 1, most).round().astype(int)]
    return out


def _com_xy(instant: GaitInstant) -> np.ndarray | None:
    """The instant's centre of mass, x and y [m] (``None`` when unknown)."""
    com = instant.center_of_mass()
    return None if com is None else com[:2]


def _joint_torque_figure(plt, instants: list[GaitInstant], robot: RobotModel, title: str = ""):
    """Torque of every joint against time [N m]: a panel per leg (its own joints), one for the
    joints of no leg (inter-module joints; a URDF robot's torso, arms, head, held) if any;
    effort limits dashed (grey where the panel's joints share one, else in the joint's colour);
    each panel's key beside it."""
    from legforce.plotting import legend_outside

    panels = [(f"leg {foot.name}", foot.leg_joints) for foot in robot.feet]
    others = robot.held_joints
    if others:
        kind = "inter-module joints" if robot.spec.kind == "modular" else "joints on no leg (held)"
        panels.append((kind, others))
    rows = (len(panels) + 1) // 2
    fig, axes = plt.subplots(rows, 2, figsize=(11, 2.2 * rows + 0.8), sharex=True,
                             squeeze=False, layout="constrained")  # fmt: skip
    times = np.array([i.time for i in instants])
    for ax, (panel, joints) in zip(axes.flat, panels, strict=False):
        colours = {}
        for joint in joints:
            line = ax.plot(times, [i.joint_torques.get(joint, np.nan) for i in instants],
                           label=joint, lw=1.2)[0]  # fmt: skip
            colours[joint] = line.get_color()
        _effort_limit_lines(ax, joints, robot.effort_limits, colours)
        ax.set_title(panel, fontsize=9)
        ax.set_ylabel("torque [N m]", fontsize=8)
        ax.grid(alpha=0.3)
        legend_outside(ax, fontsize=7)
    _shade_failures(list(axes.flat[: len(panels)]), instants)
    for ax in axes.flat[len(panels) :]:
        ax.set_visible(False)
    for column in range(min(2, len(panels))):  # the lowest panel of a column shows the time
        last = len(panels) - 1 if (len(panels) - 1) % 2 == column else len(panels) - 2
        axes[last // 2, column].xaxis.set_tick_params(labelbottom=True)
        axes[last // 2, column].set_xlabel("time [s]")
    heading = f"{title}\njoint torques" if title else "joint torques"
    fig.suptitle(heading, fontsize=10)
    return fig


def _effort_limit_lines(ax, joints, limits: dict[str, float], colours: dict[str, str]) -> None:
    """Dashed lines at ±limit: one pair per distinct limit of ``joints``, grey and labelled
    with the value when several joints share it, in the joint's colour when one has it."""
    by_value: dict[float, list[str]] = {}
    for joint in joints:
        if joint in limits:
            by_value.setdefault(float(limits[joint]), []).append(joint)
    for value, owners in by_value.items():
        colour = colours[owners[0]] if len(owners) == 1 else "0.4"
        who = f" ({owners[0]})" if len(owners) == 1 and len(joints) > 1 else ""
        for k, bound in enumerate((-value, value)):
            label = f"effort limit ±{value:g} N m{who}" if k == 0 else None
            ax.axhline(bound, color=colour, ls="--", lw=0.8, alpha=0.8, label=label)
