"""The gait's files: ``gait.json``, ``gait.csv`` and the plots (forces, margin and torque use
against time, the top view, the joint torques) of an analysed gait (:mod:`legforce.gait`)."""

from __future__ import annotations

import numpy as np

from legforce.gait.analyse import GAIT_UNITS, gait_joint_load_envelope, gait_summary
from legforce.gait.instant import GaitInstant
from legforce.robot.model import RobotModel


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

    from legforce.core.io import save_figure_atomic, to_json, write_atomic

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
    modes = (header or {}).get("failure_modes")
    write_atomic(folder / "gait.csv", gait_csv(instants, robot, modes))  # type: ignore[arg-type]
    names = ["gait.json", "gait.csv"]
    for name, fig in gait_figures(instants, robot, title).items():
        save_figure_atomic(fig, folder / name)
        names.append(name)
    return [folder / n for n in names]


def gait_csv(
    instants: list[GaitInstant], robot: RobotModel, modes: dict[str, object] | None = None
) -> str:
    """gait.csv's text: one row per instant, units in the column names; a number an instant
    does not have (a failed instant, no section) is an empty cell, never NaN. With ``modes``
    (``gait --modes``: :func:`legforce.gait.modes.gait_modes`), each instant's leg-frame
    buckling factor, its least safety factor over every mode and the segment and mode that
    govern it."""
    from legforce.core.text import csv_text

    def cell(value: float | None) -> str:
        return "" if value is None or not np.isfinite(value) else f"{value:.6g}"

    feet = robot.foot_names
    joints = robot.joint_names
    rows: list[list[object]] = [["time", "support", "ssm_m", "energy_J", *(f"N_{f}" for f in feet),
                                 "max_torque_ratio", *(f"tau_{j}_Nm" for j in joints),
                                 "utilisation", "critical_segment", "status", "flags"]]  # fmt: skip
    mode_rows = None
    if modes is not None:  # gait_modes' rows are the instants', in order
        rows[0] += ["frame_buckling_factor", "least_safety", "governing_segment", "governing_mode"]
        mode_rows = modes["instants"]  # type: ignore[index]
        if len(mode_rows) != len(instants):  # type: ignore[arg-type]
            raise ValueError("gait_csv: the failure modes are not those of these instants")
    for k, i in enumerate(instants):
        ok = not i.failure
        normals = [cell(i.normal.get(f, 0.0) if ok else None) for f in feet]
        torques = [cell(i.joint_torques.get(j)) for j in joints]
        rows.append([f"{i.time:.6g}", "+".join(i.support), cell(i.ssm), cell(i.energy),
                     *normals, cell(i.max_torque_ratio), *torques, cell(i.utilisation),
                     i.critical_segment or "", "failed" if i.failure else "ok",
                     "; ".join(i.flags)])  # fmt: skip
        if mode_rows is not None:
            rows[-1] += _modes_cells(mode_rows[k], cell)  # type: ignore[index]
    return csv_text(rows)


def _modes_cells(row: dict, cell) -> list[str]:
    """gait.csv's four failure-mode cells of one instant (empty where it has none)."""
    if row["status"] != "ok":
        return ["", "", "", ""]
    worst = row.get("governing")
    if worst is None:
        return [cell(row["frame_buckling_factor"]), "", "", ""]
    return [cell(row["frame_buckling_factor"]), cell(worst["safety"]),
            f"{worst['foot']}.{worst['segment']}", str(worst["governing_mode"])]  # fmt: skip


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
    from legforce.core.plotting import pyplot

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
    from legforce.core.plotting import legend_outside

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

    from legforce.core.plotting import legend_outside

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
    from legforce.core.plotting import legend_outside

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
