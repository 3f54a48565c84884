"""Force reports: Markdown, JSON, CSV and PNG plots of a stance's foot forces by every method."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from legforce.beams.deflections import deflections
from legforce.beams.internal import StanceInternalForces, internal_forces
from legforce.beams.structure import StanceStructure, build_structure
from legforce.beams.utilisation import SegmentUtilisation, utilisation_table
from legforce.core.errors import LegforceError
from legforce.core.io import save_figure_atomic, to_json, write_atomic
from legforce.core.text import csv_text, markdown_text
from legforce.forces import METHODS, ForceSolution, solve
from legforce.forces.distribute import imposed_displacements
from legforce.forces.solution import foot_state
from legforce.report.notes import FORCE_LEGEND, force_notes
from legforce.report.structure import (
    failure_modes_document,
    failure_modes_markdown,
    moments_figure,
    utilisation_document,
    utilisation_markdown,
)
from legforce.stance.placement import Placement

__all__ = ["Comparison", "compare_methods", "solution_document", "write_report"]


#: The report's 3-D scene (legforce view), linked from report.md.
SCENE_FILE = "scene.html"


@dataclass(frozen=True)
class Comparison:
    """Every method's solution of one stance (or the reason it does not apply)."""

    placement: Placement
    solutions: dict[str, ForceSolution]
    failures: dict[str, str]


def compare_methods(placement: Placement, **options: object) -> Comparison:
    """Solve ``placement`` by every method; methods that do not apply record why."""
    solutions, failures = {}, {}
    for method in METHODS:
        try:
            solutions[method] = solve(placement, method, **options)  # type: ignore[arg-type]
        except LegforceError as exc:
            failures[method] = str(exc)
    return Comparison(placement, solutions, failures)


def solution_document(
    placement: Placement, solution: ForceSolution, structure: StanceStructure | None = None
) -> dict[str, object]:
    """The JSON document of ``legforce solve``: forces, residual, torques, structure, stance
    (``structure``: the stance's, when already built)."""
    doc = solution.to_dict()
    doc["notes"] = force_notes(solution)
    doc["robot"] = placement.robot.name
    doc["terrain"] = placement.surface.name
    doc["placement"] = {
        "base_position": placement.base_position.tolist(),
        "base_rotation": placement.base_rotation.tolist(),
        "q": placement.robot.joint_angles(placement.q),
        "residual": placement.residual_m,
    }
    try:
        structure = build_structure(placement) if structure is None else structure
    except LegforceError as exc:
        for key in ("structure", "internal", "deflections", "failure_modes"):
            doc[key] = {"unavailable": str(exc)}
        return doc
    doc["structure"] = structure.to_dict()
    doc["internal"] = internal_forces(structure, solution.forces_world_by_foot).to_dict()
    doc["failure_modes"] = failure_modes_document(structure, solution)
    doc["deflections"] = deflections(
        structure,
        solution.contacts,
        solution.forces_world,
        solution.load.reference,
        _foot_displacements(solution),
    )
    return doc


def _foot_displacements(solution: ForceSolution) -> np.ndarray | None:
    """(n, 3) where each foot is relative to its nominal foothold (contact frames) [m]: the
    foothold errors, plus the slips and gaps of the methods on unilateral frictional contacts."""
    imposed = imposed_displacements(
        solution.contacts,
        solution.diagnostics.get("foothold_errors_m"),  # type: ignore[arg-type]
    )
    if any(f.moved_m is None for f in solution.feet):  # pinned feet: only the errors
        return imposed
    moved = np.array([f.moved_m for f in solution.feet])
    return moved if imposed is None else imposed + moved


def format_mm(value_m: float | None) -> str:
    """A length [m] in millimetres to 4 decimals (rounded first, so never ``-0.0000``); ``-``
    for none (a pinned method's slip)."""
    return "-" if value_m is None else f"{round(1e3 * value_m, 4) + 0.0:.4f}"


def comparison_table(comparison: Comparison) -> str:
    """Plain-text table, at most 100 columns: one column per method, one block of foot rows per
    quantity (normal force, friction use, slip, status: ``slip``, ``LIFT-OFF``, ``slides``,
    ``lifted``, ``unloaded`` or ``ok``), the equilibrium residuals last."""
    methods = list(comparison.solutions)
    widths = [max(len(m), 8) + 2 for m in methods]
    feet = comparison.placement.support

    def row(label: str, cells: list[str]) -> str:
        return f"{label:<6}" + "".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True))

    def block(title: str, cell) -> list[str]:
        rows = [title]
        for k, foot in enumerate(feet):
            rows.append(row(foot, [cell(comparison.solutions[m].feet[k]) for m in methods]))
        return rows

    def use(f) -> str:
        return f"{f.friction_use:.3f}" if np.isfinite(f.friction_use) else "inf"

    lines = [row("", methods)]
    lines += block("N [N]", lambda f: f"{f.N:.3f}")
    lines += block("T/muN [-]", use)
    if any(f.moved_m is not None for s in comparison.solutions.values() for f in s.feet):
        lines += block("slip [mm] (- : feet pinned)", lambda f: format_mm(f.slip_m))
    lines += block("status", lambda f: f.status)
    lines.append(
        row("resid.", [f"{comparison.solutions[m].residual.relative:.1e}" for m in methods])
    )
    for method, reason in comparison.failures.items():
        lines += textwrap.wrap(f"{method}: not applicable: {reason}", 100, subsequent_indent="  ")
    return "\n".join(lines) + "\n"


def _markdown(
    comparison: Comparison,
    main: ForceSolution,
    plots: list[str],
    legs: _Legs | str,
    document_modes: dict[str, object] | None = None,
) -> str:
    p = comparison.placement
    md = markdown_text
    out = [
        f"# Foot forces: {md(p.robot.name)} on {md(p.surface.name)}",
        "",
        f"* weight {main.load.weight_N:.3f} N, mass {p.robot.mass:.3f} kg, centre of mass "
        f"{np.round(main.load.com, 4).tolist()} m",
        f"* support feet: {', '.join(md(f) for f in p.support)}; "
        f"placement residual {p.residual_m:.2e} m",
        _markdown_load(main),
        f"* main method: {main.method} "
        f"(redundants: {main.diagnostics.get('redundant_count', 'n/a')}); "
        f"equilibrium residual {main.residual.relative:.2e} of the weight",
        "* friction cone of the QP: " + str(comparison.solutions["qp"].diagnostics.get("cone"))
        if "qp" in comparison.solutions
        else "* QP: not applicable",
        "",
        "## Forces by the main method",
        "",
        "| foot | Fx [N] | Fy [N] | Fz [N] | N [N] | T [N] | mu | T/(mu N) | status |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for f in main.feet:
        use = f"{f.friction_use:.3f}" if np.isfinite(f.friction_use) else "inf"
        out.append(
            f"| {md(f.name)} | {f.force[0]:.3f} | {f.force[1]:.3f} | {f.force[2]:.3f} | "
            f"{f.N:.3f} | {f.T:.3f} | {f.mu:.2f} | {use} | {f.status} |"
        )
    notes = force_notes(main)
    out += ["", FORCE_LEGEND + ".", *([""] if notes else []), *(f"* {md(n)}" for n in notes)]
    out += [
        "",
        "## Normal force by method [N] (status: slip, LIFT-OFF, unloaded or ok)",
        "",
        "| foot | " + " | ".join(comparison.solutions) + " |",
    ]
    out.append("|---|" + "---|" * len(comparison.solutions))
    for k, foot in enumerate(p.support):
        out.append(
            f"| {md(foot)} | "
            + " | ".join(
                f"{s.feet[k].N:.3f} {s.feet[k].status}" for s in comparison.solutions.values()
            )
            + " |"
        )
    for method, reason in comparison.failures.items():
        out.append(f"\n*{method}* not applicable: {md(reason)}")
    out += ["", "## Joint torques by the main method [N m]", "", "| joint | torque |", "|---|---|"]
    out += [f"| {md(name)} | {tau:.4f} |" for name, tau in main.joint_torques.items()]
    out += _markdown_joint_loads(main)
    out.append("")
    if isinstance(legs, str):
        out += ["## Leg segments: internal forces and utilisation", "", f"unavailable: {md(legs)}"]
    else:
        out += utilisation_markdown(legs.rows)
        out += failure_modes_markdown(document_modes)
    out += [
        "",
        "## 3-D scene",
        "",
        f"[{SCENE_FILE}]({SCENE_FILE}): the stance by the main method in 3-D (opens offline in a "
        "browser; drag to turn): forces as arrows with a scale bar, friction cones, support "
        "polygon, centre of mass.",
    ]
    out += ["", "## Plots", ""] + [f"![{name}]({name})" for name in plots]
    return "\n".join(out) + "\n"


def _markdown_joint_loads(solution: ForceSolution) -> list[str]:
    """The report's table of joint loads (:mod:`legforce.robot.joint_loads`); none without them."""
    if not solution.joint_loads:
        return []

    def cell(value: float) -> str:  # rounded first, so never -0.0000; "-" for none
        return f"{round(value, 4) + 0.0:.4f}" if np.isfinite(value) else "-"

    out = [
        "",
        "## Joint loads by the main method",
        "",
        "What each joint transmits from its parent to the bodies it moves: the force along its "
        "axis (axial, + when the parent pushes along the axis) and normal to it (radial), the "
        "moment about the axes normal to it at the joint origin (tilting) and about the axis "
        "(torque: a revolute joint's motor torque, as above; a prismatic joint's actuator holds "
        "the axial force).",
        "",
        "| joint | kind | axial [N] | radial [N] | tilting [N m] | torque [N m] |",
        "|---|---|---|---|---|---|",
    ]
    for load in solution.joint_loads:
        parts = (load.axial_N, load.radial_N, load.tilting_Nm, load.torque_Nm)
        out.append(f"| {markdown_text(load.joint)} | {load.kind} | "
                   + " | ".join(cell(v) for v in parts) + " |")  # fmt: skip
    return out


def _markdown_load(solution: ForceSolution) -> str:
    """The report's line on the external load."""
    external = solution.load.external
    if external is None:
        return "* external load: none (the weight alone)"
    text = (
        f"* external load {np.round(external.force, 6).tolist()} N at "
        f"{np.round(external.point, 6).tolist()} m"
    )
    if np.any(external.moment):
        text += f", moment {np.round(external.moment, 6).tolist()} N m"
    return text + (f", on module {markdown_text(external.module)}" if external.module else "")


_CSV_COLUMNS = ("method", "foot", "Fx_N", "Fy_N", "Fz_N", "N_N", "T_N", "mu", "friction_use",
                "slip", "lift_off")  # fmt: skip


def _csv(comparison: Comparison) -> str:
    rows: list[list[object]] = [list(_CSV_COLUMNS)]
    for method, solution in comparison.solutions.items():
        for f in solution.feet:
            rows.append(
                [
                    method,
                    f.name,
                    *(f"{v:.9g}" for v in f.force),
                    f"{f.N:.9g}",
                    f"{f.T:.9g}",
                    f.mu,
                    f"{f.friction_use:.9g}",
                    int(f.slip),
                    int(f.lift_off),
                ]
            )
    return csv_text(rows)


_FOOT_STATE_COLOURS = {"ok": "tab:green", "slip": "tab:red", "lift-off": "0.55"}
_FOOT_STATE_KEYS = {
    "ok": "holds (T <= mu N)",
    "slip": "slips (T > mu N)",
    "lift-off": "lifts off (N < 0)",
}
_USE_CAP = 10.0  # friction-use bars are cut at this height (the value is written above)


def _stance_title(comparison: Comparison, what: str, method: str | None = None) -> str:
    p = comparison.placement
    by = f", {method} method" if method else ""
    return f"{p.robot.name} on {p.surface.name}: {what}{by}"


def _force_view_figure(comparison: Comparison, main: ForceSolution, view: str):
    """Top (``"top"``: x-y) or side (``"side"``: x-z) view of the feet, their forces as arrows
    with a scale arrow (its value in N and length in m), the centre of mass and, in the top
    view, the support polygon, in the side view the terrain profile."""
    from scipy.spatial import ConvexHull

    from legforce.core.plotting import foot_label_offsets, legend_outside, pyplot, reference_value

    plt = pyplot()
    p = comparison.placement
    i, j = (0, 1) if view == "top" else (0, 2)
    points = np.array([f.point for f in main.feet])
    forces = main.forces_world
    largest_N = float(np.abs(forces[:, [i, j]]).max(initial=0.0))
    span_m = max(float(np.ptp(points[:, :2], axis=0).max()), 0.1)
    scale_m_per_N = 0.25 * span_m / max(largest_N, 1e-12)
    com = main.load.com
    fig, ax = plt.subplots(figsize=(7.5, 4.5), layout="constrained")
    if view == "top" and len(points) >= 3:
        hull = ConvexHull(points[:, :2])
        ring = points[np.append(hull.vertices, hull.vertices[0])]
        ax.fill(ring[:, 0], ring[:, 1], alpha=0.15, color="tab:blue", label="support polygon")
    if view == "side":
        xs = np.linspace(points[:, 0].min() - 0.2, points[:, 0].max() + 0.2, 200)
        y_mean = float(points[:, 1].mean())
        try:
            zs = [p.surface.height(x, y_mean) for x in xs]
            label = f"terrain at y = {y_mean + 0.0:.3f} m"
            ax.plot(xs, zs, color="0.4", lw=1, label=label.replace("-0.000", "0.000"))
        except LegforceError:
            pass
    ax.scatter(points[:, i], points[:, j], color="k", s=18, zorder=3, label="foot contact")
    arrows = ax.quiver(
        points[:, i],
        points[:, j],
        forces[:, i] * scale_m_per_N,
        forces[:, j] * scale_m_per_N,
        angles="xy",
        scale_units="xy",
        scale=1,
        color="tab:red",
        width=0.006,
        label=f"foot force, {'x-y' if view == 'top' else 'x-z'} part",
        zorder=2,
    )
    reference_N = reference_value(largest_N)
    reference_m = reference_N * scale_m_per_N
    ax.text(1.02, 0.12, "force scale:", transform=ax.transAxes, fontsize=8)
    # the key's arrow starts at x = 1.03 (its tail: labelpos "W" pivots the key at its tail)
    ax.quiverkey(arrows, 1.03, 0.08, reference_m, "", coordinates="axes", labelpos="W")
    ax.text(
        1.02,
        0.0,
        f"{reference_N:g} N = {reference_m:.3g} m",
        transform=ax.transAxes,
        fontsize=8,
    )
    sides = None
    if view == "side":
        sides = np.where(points[:, 1] >= points[:, 1].mean(), 1.0, -1.0)
    tips = points[:, [i, j]] + forces[:, [i, j]] * scale_m_per_N
    ax.update_datalim(tips)  # quiver does not widen the view to its arrow tips
    ax.margins(0.12)  # room for the foot labels beside the outermost feet
    ax.autoscale_view()
    offsets = foot_label_offsets(points[:, [i, j]], sides, tips - points[:, [i, j]])
    for f, (xytext, ha, va) in zip(main.feet, offsets, strict=True):
        ax.annotate(
            f.name,
            (f.point[i], f.point[j]),
            textcoords="offset points",
            xytext=xytext,
            ha=ha,
            va=va,
            fontsize=9,
        )
    ax.scatter([com[i]], [com[j]], marker="x", color="tab:blue", s=80, label="centre of mass")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]" if view == "top" else "z [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    where = "top view (x-y)" if view == "top" else "side view (x-z, looking along y)"
    ax.set_title(_stance_title(comparison, where, main.method), fontsize=10)
    legend_outside(ax)
    return fig


def _friction_use_figure(comparison: Comparison, main: ForceSolution):
    """Bars of ``T / (mu N)`` per foot coloured by the foot's state (holds, slips, lifts off),
    with the slip limit 1 and a colour key; the value is written above each bar."""
    from matplotlib.patches import Patch

    from legforce.core.plotting import legend_outside, pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.8), layout="constrained")
    states = [foot_state(f) for f in main.feet]
    finite = [f.friction_use for f in main.feet if np.isfinite(f.friction_use)]
    top = min(max([1.2, *finite]) * 1.15, _USE_CAP * 1.15)
    heights = [
        top / 1.15 if s == "lift-off" else min(f.friction_use, _USE_CAP)
        for f, s in zip(main.feet, states, strict=True)
    ]
    names = [f.name for f in main.feet]
    bars = ax.bar(names, heights, color=[_FOOT_STATE_COLOURS[s] for s in states])
    for bar, f, s in zip(bars, main.feet, states, strict=True):
        text = "lift-off" if s == "lift-off" else f"{f.friction_use:.2f}"
        ax.annotate(
            text,
            (bar.get_x() + bar.get_width() / 2, bar.get_height()),
            textcoords="offset points",
            xytext=(0, 2),
            ha="center",
            va="bottom",
            fontsize=8,
        )
    ax.set_ylim(0, top)
    limit = ax.axhline(1.0, color="k", lw=1, ls="--")
    handles = [
        Patch(color=_FOOT_STATE_COLOURS[s], label=_FOOT_STATE_KEYS[s]) for s in _FOOT_STATE_KEYS
    ]
    handles.append(limit)
    labels = [h.get_label() for h in handles[:-1]] + ["slip limit T / (mu N) = 1"]
    ax.set_xlabel("support foot")
    ax.set_ylabel("friction use T / (mu N) [-]")
    ax.set_title(_stance_title(comparison, "friction use per foot", main.method), fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    legend_outside(ax, handles=handles, labels=labels)
    return fig


def _forces_by_method_figure(comparison: Comparison):
    """Grouped bars: each support foot's normal force by every method that applied."""
    from legforce.core.plotting import legend_outside, pyplot

    plt = pyplot()
    p = comparison.placement
    fig, ax = plt.subplots(figsize=(8, 3.8), layout="constrained")
    methods = list(comparison.solutions)
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(p.support))
    for k, method in enumerate(methods):
        normals = [f.N for f in comparison.solutions[method].feet]
        ax.bar(x + k * width, normals, width, label=method)
    ax.set_xticks(x + width * (len(methods) - 1) / 2, p.support)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("support foot")
    ax.set_ylabel("normal force N [N]")
    ax.set_title(_stance_title(comparison, "normal force by method"), fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    legend_outside(ax, title="method", title_fontsize=8)
    return fig


def report_figures(comparison: Comparison, main: ForceSolution) -> dict[str, object]:
    """The report's matplotlib figures by file name (``top_view.png``, ``side_view.png``,
    ``friction_use.png``, ``forces_by_method.png``); the caller saves or closes them."""
    return {
        "top_view.png": _force_view_figure(comparison, main, "top"),
        "side_view.png": _force_view_figure(comparison, main, "side"),
        "friction_use.png": _friction_use_figure(comparison, main),
        "forces_by_method.png": _forces_by_method_figure(comparison),
    }


@dataclass(frozen=True)
class _Legs:
    """The main solution's structure, internal forces and utilisation rows."""

    structure: StanceStructure
    internal: StanceInternalForces
    rows: list[SegmentUtilisation]


def _legs(placement: Placement, main: ForceSolution) -> _Legs | str:
    """The legs' structural results (or why the structure cannot be built)."""
    try:
        structure = build_structure(placement)
    except LegforceError as exc:
        return str(exc)
    internal = internal_forces(structure, main.forces_world_by_foot)
    return _Legs(structure, internal, utilisation_table(internal))


def _plots(
    comparison: Comparison, main: ForceSolution, folder: Path, legs: _Legs | str
) -> list[str]:
    figures = report_figures(comparison, main)
    if not isinstance(legs, str):
        what = "bending moments along the legs, utilisation by colour"
        figures["moments.png"] = moments_figure(
            _stance_title(comparison, what, main.method), legs.structure, legs.rows,
            main.forces_world_by_foot,
        )  # fmt: skip
    for name, fig in figures.items():
        save_figure_atomic(fig, folder / name)
    return list(figures)


def write_report(
    comparison: Comparison, folder: Path, main_method: str = "flexibility"
) -> list[Path]:
    """Write ``report.md``, ``report.json``, ``forces.csv`` and the PNG plots into ``folder``
    (with the legs' structure: ``moments.png``, the utilisation table and its JSON,
    :mod:`legforce.report.structure`)."""
    if main_method not in comparison.solutions:
        reason = comparison.failures.get(main_method, "not computed")
        raise LegforceError(f"report: the main method {main_method} failed: {reason}")
    folder.mkdir(parents=True, exist_ok=True)
    main = comparison.solutions[main_method]
    legs = _legs(comparison.placement, main)
    plots = _plots(comparison, main, folder, legs)
    structure = None if isinstance(legs, str) else legs.structure
    document = solution_document(comparison.placement, main, structure)
    document["utilisation"] = (
        {"unavailable": legs} if isinstance(legs, str) else utilisation_document(legs.rows)
    )
    document["comparison"] = {m: s.to_dict() for m, s in comparison.solutions.items()}
    document["not_applicable"] = comparison.failures
    write_atomic(folder / "report.json", to_json(document))
    write_atomic(folder / "forces.csv", _csv(comparison))
    _write_scene(comparison, main, folder / SCENE_FILE)
    modes = document.get("failure_modes")
    write_atomic(folder / "report.md", _markdown(comparison, main, plots, legs, modes))  # type: ignore[arg-type]
    return [folder / n for n in ("report.md", "report.json", "forces.csv", SCENE_FILE, *plots)]


def _write_scene(comparison: Comparison, main: ForceSolution, path: Path) -> None:
    """The report's 3-D scene (``legforce view`` of the stance by the main method)."""
    from legforce.view import build_scene, frame_input_of_solution, write_scene_html

    p = comparison.placement
    frame = frame_input_of_solution(p, main, notes=force_notes(main))
    scene = build_scene(p.robot, p.surface, [frame], f"{p.robot.name} on {p.surface.name}")
    write_scene_html(scene, path)
