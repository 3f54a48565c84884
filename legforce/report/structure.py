"""The structural part of the force report: the legs' utilisation table and moment diagrams.

From the main method's foot forces and the stance's structure (:mod:`legforce.beams.structure`),
:mod:`legforce.beams.internal` gives every support segment's internal forces;
:mod:`legforce.beams.utilisation` sums them up per segment. Here they become

* the Markdown table (largest ``|N|, |T|, |M|``, von Mises stress, safety, utilisation and the
  critical station per leg and segment) and its JSON twin;
* ``moments.png``: the legs as their segment polylines, hip to foot, in a side view (x-z), a
  front view (y-z: legs that reach sideways, as the hexapod's, lie in it) and a top view (x-y),
  each segment coloured by its utilisation (grey without a section), and the
  bending moment ``|M| = sqrt(M_y^2 + M_z^2)`` drawn along each segment as a structural
  engineer's moment diagram: an offset curve perpendicular to the segment in the view plane, on
  the tension side of the segment's largest moment (the side of ``x cross M`` there, as far as
  the view shows it), at one scale for every view (a scale bar states it); a segment the view
  shows shorter than :data:`FORESHORTENED` of its length gets its diagram in the other views
  only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from legforce.beams.internal import segment_forces
from legforce.beams.structure import StanceStructure
from legforce.beams.utilisation import SegmentUtilisation, worst_utilisation
from legforce.core.text import markdown_text

__all__ = [
    "MomentDiagram",
    "diagram_scale_m_per_Nm",
    "moment_diagrams",
    "moments_figure",
    "utilisation_document",
    "utilisation_markdown",
]

#: stations of a drawn moment diagram (``|M|`` is not linear along a segment where both bending
#: components vary: more stations than the table's five draw its curve)
DIAGRAM_STATIONS = 21
#: the largest moment's diagram is drawn this fraction of the stance's extent (legforce's
#: choice: readable beside legs of a similar length)
DIAGRAM_FRACTION = 0.12

#: units of the report JSON's ``utilisation`` entries
UTILISATION_UNITS = {"max_N": "N", "max_T": "N m", "max_M": "N m", "max_sigma_vm": "Pa",
                     "safety": "-", "utilisation": "-", "critical_s": "m"}  # fmt: skip
_VIEWS = {"side": (0, 2), "front": (1, 2), "top": (0, 1)}
_VIEW_TITLES = {
    "side": "side view (x-z, looking along y)",
    "front": "front view (y-z, looking along x)",
    "top": "top view (x-y)",
}
#: a segment whose view shows less than this fraction of its length is seen nearly end on: its
#: diagram would be a spike, and is left to the other views (legforce's choice)
FORESHORTENED = 0.3
_NO_SECTION = "no section"


# ----------------------------------------------------------------------------- the table


def utilisation_markdown(rows: list[SegmentUtilisation]) -> list[str]:
    """The report's utilisation section (Markdown lines): the table and the critical segment."""
    out = [
        "## Leg segments: internal forces and utilisation by the main method",
        "",
        "Each support leg is a cantilever from its hip under its foot force; largest values over "
        "five stations per segment (local axes, `s` from the proximal end); utilisation = "
        "sigma_vm / allowable = 1 / safety.",
        "",
        "| leg | segment | max \\|N\\| [N] | max \\|T\\| [N m] | max \\|M\\| [N m] | "
        "max sigma_vm [MPa] | safety [-] | utilisation [%] | critical station s [m] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r.max_sigma_vm_Pa is None or r.utilisation is None:
            stress = [_NO_SECTION] * 4
        else:
            stress = [
                f"{r.max_sigma_vm_Pa / 1e6:.3f}",
                _safety_text(r.safety),
                f"{100 * r.utilisation:.2f}",
                f"{r.critical_s_m:.4f}",
            ]
        out.append(
            f"| {markdown_text(r.foot)} | {markdown_text(r.segment)} | {r.max_N_N:.3f} | "
            f"{r.max_T_Nm:.4f} | {r.max_M_Nm:.4f} | " + " | ".join(stress) + " |"
        )
    out += ["", _critical_line(rows)]
    return out


def _safety_text(safety: float | None) -> str:
    if safety is None:
        return _NO_SECTION
    return "inf (unstressed)" if not np.isfinite(safety) else f"{safety:.2f}"


def _critical_line(rows: list[SegmentUtilisation]) -> str:
    worst = worst_utilisation(rows)
    if worst is None:
        return (
            "Critical segment: none: no segment has a section and material (no section: "
            "stiffnesses only, no stresses)."
        )
    return (
        f"Critical segment of the stance: **{markdown_text(worst.label)}** "
        f"at s = {worst.critical_s_m:.4f} m: "
        f"sigma_vm {worst.max_sigma_vm_Pa / 1e6:.3f} MPa, safety {_safety_text(worst.safety)}, "  # type: ignore[operator]
        f"utilisation {100 * worst.utilisation:.2f} %."  # type: ignore[operator]
    )


def utilisation_document(rows: list[SegmentUtilisation]) -> dict[str, object]:
    """The report JSON's ``utilisation``: units, one entry per segment, the critical one."""
    worst = worst_utilisation(rows)
    return {
        "units": UTILISATION_UNITS,
        "segments": [r.to_dict() for r in rows],
        "critical": None if worst is None else worst.to_dict(),
    }


def failure_modes_document(structure: StanceStructure, solution) -> dict[str, object]:
    """The JSON's ``failure_modes``: the leg frame's buckling and every segment's modes
    (:mod:`legforce.beams.stance_modes`), or why they are unavailable."""
    from legforce.beams.frame_buckling import load_point
    from legforce.beams.stance_modes import stance_modes
    from legforce.core.errors import LegforceError

    try:
        found = stance_modes(structure, solution.forces_world_by_foot, load_point(solution.load))
    except LegforceError as exc:
        return {"unavailable": str(exc)}
    return found.to_dict()


def _mode_cells(seg: dict, modes: list[str]) -> tuple[list[str], str]:
    """One segment's safety-factor cells by mode (``n/a``: unchecked for its section; ``inf``:
    never reached; ``-``: no section at all) and its governing mode, for both tables."""
    if not seg["checked"]:
        return ["-" for _ in modes], "no section: unchecked"
    cells = [
        "n/a" if m in seg["unchecked_modes"]
        else "inf" if seg["modes"][m] is None else f"{seg['modes'][m]:.2f}"
        for m in modes
    ]  # fmt: skip
    return cells, str(seg["governing_mode"])


def failure_modes_markdown(document: dict[str, object] | None) -> list[str]:
    """The report's failure-mode section (Markdown lines) from ``failure_modes_document``."""
    if not document:
        return []
    out = ["", "## Leg segments: every failure mode (safety factors [-])", ""]
    if "unavailable" in document:
        return [*out, f"unavailable: {markdown_text(str(document['unavailable']))}"]
    frame = document["frame_buckling"]
    assert isinstance(frame, dict)
    if frame["factor"] is None:
        out.append("Leg frame buckling: no compression that buckles it.")
    else:
        out.append(
            f"Leg frame buckling factor {frame['factor']:.4g} [-] (linear eigenvalue, the "
            f"loads times it make the frame neutrally stable); the mode bends "
            f"{markdown_text(str(frame['mode']))}."
        )
    modes = list(document["modes"])  # type: ignore[call-overload]
    out += ["", "| leg.segment | " + " | ".join(f"{m} [-]" for m in modes)
            + " | governing | wall [mm] |", "|---|" + "---|" * (len(modes) + 2)]  # fmt: skip
    for seg in document["segments"]:  # type: ignore[union-attr]
        name = f"| {markdown_text(seg['foot'])}.{markdown_text(seg['segment'])} | "
        cells, governing = _mode_cells(seg, modes)
        wall = "-" if seg["wall_m"] is None else f"{1e3 * seg['wall_m']:.3f}"
        out.append(name + " | ".join(cells) + f" | {governing} | {wall} |")
    out += ["", "inf: never reached (a segment in tension cannot buckle); n/a: unchecked for the "
            f"section (local walls of a section given by its constants). Not checked: "
            f"{document['not_checked']}."]  # fmt: skip
    return out


def failure_modes_text(document: dict[str, object] | None) -> list[str]:
    """``solve --modes``: the failure-mode table as plain text (the same cells as
    :func:`failure_modes_markdown`, one line per segment)."""
    if not document:
        return []
    if "unavailable" in document:
        return [f"failure modes unavailable: {document['unavailable']}"]
    frame = document["frame_buckling"]
    assert isinstance(frame, dict)
    out = [
        "leg frame buckling: no compression that buckles it" if frame["factor"] is None
        else f"leg frame buckling factor {frame['factor']:.4g} [-] (linear eigenvalue); the "
        f"mode bends {frame['mode']}",
    ]  # fmt: skip
    modes = list(document["modes"])  # type: ignore[call-overload]
    widths = [max(len(m), 7) for m in modes]
    out += ["", "safety factors [-] by mode (inf: never reached, n/a: unchecked for the section)",
            f"{'segment':<12} " + " ".join(f"{m:>{w}}" for m, w in zip(modes, widths, strict=True))
            + "  governing"]  # fmt: skip
    for seg in document["segments"]:  # type: ignore[union-attr]
        name = f"{seg['foot']}.{seg['segment']}"
        cells, governing = _mode_cells(seg, modes)
        row = " ".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True))
        out.append(f"{name:<12} {row}  {governing}")
    return [*out, f"not checked: {document['not_checked']}"]


# ----------------------------------------------------------------------------- the diagrams


@dataclass(frozen=True)
class MomentDiagram:
    """The bending-moment diagram of one segment in one view.

    Attributes
    ----------
    foot, segment
        The leg and the segment's name.
    s_m
        (k,) stations from the proximal end [m].
    moment_Nm
        (k,) ``|M| = sqrt(M_y^2 + M_z^2)`` [N m] at the stations.
    base_m
        (k, 2) the stations in the view plane [m].
    side
        (2,) unit normal of the segment in the view plane, towards the drawn diagram (``None``:
        the segment is seen nearly end on, :data:`FORESHORTENED`, and no diagram is drawn).
    """

    foot: str
    segment: str
    s_m: np.ndarray
    moment_Nm: np.ndarray
    base_m: np.ndarray
    side: np.ndarray | None

    def curve_m(self, scale_m_per_Nm: float) -> np.ndarray | None:
        """(k, 2) the diagram: each station offset by ``|M|`` times the scale along ``side``."""
        if self.side is None:
            return None
        return self.base_m + scale_m_per_Nm * self.moment_Nm[:, None] * self.side


def moment_diagrams(
    structure: StanceStructure,
    forces_world: dict[str, np.ndarray],
    view: str,
    stations: int = DIAGRAM_STATIONS,
) -> list[MomentDiagram]:
    """The moment diagram of every segment of ``structure`` under ``forces_world`` (foot name ->
    (3,) world force [N]) in ``view`` (``"side"``: x-z, ``"front"``: y-z, ``"top"``: x-y),
    module notes."""
    i, j = _VIEWS[view]
    hips = np.array([leg.segments[0].start[[i, j]] for leg in structure.legs])
    centre = hips.mean(axis=0)
    out = []
    for leg in structure.legs:
        force = np.asarray(forces_world[leg.foot], dtype=float)
        for seg in leg.segments:
            forces = segment_forces(leg.foot, seg, leg.foot_point, force, stations)
            moment = np.hypot(forces.resultants[:, 4], forces.resultants[:, 5])
            weights = forces.s_m / seg.length
            points = seg.start + np.outer(weights, seg.end - seg.start)
            peak = int(np.argmax(moment))
            bending = np.cross(leg.foot_point - points[peak], force)
            bending = bending - bending.dot(seg.axes[0]) * seg.axes[0]
            tension = np.cross(seg.axes[0], bending)[[i, j]]
            side = _side(points[:, [i, j]], seg.length, tension, centre)
            out.append(
                MomentDiagram(leg.foot, seg.name, forces.s_m, moment, points[:, [i, j]], side)
            )
    return out


def _side(
    base: np.ndarray, length_m: float, tension: np.ndarray, centre: np.ndarray
) -> np.ndarray | None:
    """The unit normal of the projected segment ``base`` (of true length ``length_m``) towards
    its tension side ``tension`` (projected), or away from ``centre`` where the view hides the
    tension side; ``None`` for a segment seen nearly end on (:data:`FORESHORTENED`)."""
    along = base[-1] - base[0]
    length = float(np.hypot(*along))
    if length < FORESHORTENED * length_m:
        return None
    normal = np.array([-along[1], along[0]]) / length
    towards = float(normal @ tension)
    if abs(towards) <= 0.1 * float(np.hypot(*tension)) or not np.any(tension):
        towards = float(normal @ (0.5 * (base[0] + base[-1]) - centre)) or 1.0
    return normal if towards > 0 else -normal


def _extent_m(structure: StanceStructure, view: str) -> float:
    i, j = _VIEWS[view]
    points = np.array(
        [p[[i, j]] for leg in structure.legs for s in leg.segments for p in (s.start, s.end)]
    )
    return max(float(np.ptp(points, axis=0).max()), 0.1)


def diagram_scale_m_per_Nm(structure: StanceStructure, largest_Nm: float) -> float:
    """Drawing scale of the moment diagrams [m per N m]: the largest moment ``largest_Nm`` is
    drawn :data:`DIAGRAM_FRACTION` of the largest extent of the views (as if it were 1 N m when
    every moment is zero)."""
    extent_m = max(_extent_m(structure, view) for view in _VIEWS)
    return DIAGRAM_FRACTION * extent_m / (largest_Nm if largest_Nm > 0 else 1.0)


# ----------------------------------------------------------------------------- the figure


def _colour_top(worst: float) -> float:
    """Top of the colour scale: the smallest 1, 2 or 5 times a power of ten not below the worst
    utilisation (so a lightly used leg still shows its contrasts; 1 is marked when reached)."""
    if not np.isfinite(worst) or worst <= 0:
        return 1.0
    power = 10.0 ** math.floor(math.log10(worst))
    for mantissa in (1.0, 2.0, 5.0, 10.0):
        if mantissa * power >= worst * (1 - 1e-12):
            return mantissa * power
    return 10.0 * power  # pragma: no cover


def moments_figure(
    title: str,
    structure: StanceStructure,
    rows: list[SegmentUtilisation],
    forces_world: dict[str, np.ndarray],
):
    """``moments.png``: side, front and top views of the support legs coloured by utilisation
    with their moment diagrams (module notes); ``title`` names robot, terrain and method."""
    from legforce.core.plotting import legend_outside, pyplot, reference_value

    plt = pyplot()
    use = {r.label: r.utilisation for r in rows}
    worst = worst_utilisation(rows)
    top = _colour_top(worst.utilisation if worst is not None else 0.0)  # type: ignore[arg-type]
    cmap, norm = plt.get_cmap("plasma"), plt.Normalize(0.0, top)
    diagrams = {v: moment_diagrams(structure, forces_world, v) for v in _VIEWS}
    largest_Nm = max((float(d.moment_Nm.max()) for d in diagrams["top"]), default=0.0)
    scale = diagram_scale_m_per_Nm(structure, largest_Nm)
    reference_Nm = reference_value(largest_Nm)
    fig, panels = plt.subplot_mosaic(
        [["side", "front"], ["top", "top"]], figsize=(10, 9.5), layout="constrained",
        height_ratios=[1.0, 1.25],
    )  # fmt: skip
    for view, ax in panels.items():
        _draw_view(ax, view, structure, diagrams[view], use, cmap, norm, scale)
        _scale_bar(ax, reference_Nm, scale)
        ax.set_xlabel("xyz"[_VIEWS[view][0]] + " [m]")
        ax.set_ylabel("xyz"[_VIEWS[view][1]] + " [m]")
        ax.set_title(_VIEW_TITLES[view], fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes = [panels[v] for v in _VIEWS]
    if worst is not None:
        bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.6)
        bar.set_label("utilisation sigma_vm / allowable [-]")
        if top >= 1.0:
            bar.ax.axhline(1.0, color="k", lw=1.5)
    handles = _key(worst is None)
    labels = [h.get_label() for h in handles]
    legend_outside(panels["top"], side="below", ncol=2, handles=handles, labels=labels)
    fig.suptitle(title, fontsize=10)
    return fig


def _draw_view(ax, view, structure, diagrams, use, cmap, norm, scale) -> None:
    """The legs, their joints, feet and moment diagrams in one view."""
    from legforce.core.plotting import foot_label_offsets

    i, j = _VIEWS[view]
    by_segment = {(d.foot, d.segment): d for d in diagrams}
    for leg in structure.legs:
        for seg in leg.segments:
            label = f"{leg.foot}.{seg.name}"
            u = use.get(label)
            colour = "0.65" if u is None else cmap(norm(u))
            ax.plot(*np.array([seg.start[[i, j]], seg.end[[i, j]]]).T, color=colour, lw=3.5,
                    solid_capstyle="round", zorder=2, gid=f"leg|{label}|{view}")  # fmt: skip
            d = by_segment[(leg.foot, seg.name)]
            curve = d.curve_m(scale)
            if curve is None:
                continue
            ring = np.vstack([d.base_m, curve[::-1]])
            ax.fill(ring[:, 0], ring[:, 1], color="tab:blue", alpha=0.18, lw=0, zorder=1)
            ax.plot(curve[:, 0], curve[:, 1], color="tab:blue", lw=1, zorder=3,
                    gid=f"moment|{label}|{view}")  # fmt: skip
            for end in (0, -1):
                ax.plot(*np.array([d.base_m[end], curve[end]]).T, color="tab:blue", lw=0.6)
    joints = np.array([s.start[[i, j]] for leg in structure.legs for s in leg.segments])
    ax.scatter(joints[:, 0], joints[:, 1], s=10, color="k", zorder=4)
    feet = structure.foot_points()[:, [i, j]]
    ax.scatter(feet[:, 0], feet[:, 1], marker="v", s=24, color="k", zorder=4)
    ax.margins(0.1)
    names, points = _foot_groups(structure.feet, feet, 0.05 * _extent_m(structure, view))
    for name, (xytext, ha, va), point in zip(names, foot_label_offsets(points), points,
                                              strict=True):  # fmt: skip
        ax.annotate(name, point, textcoords="offset points", xytext=xytext, ha=ha, va=va,
                    fontsize=8)  # fmt: skip


def _foot_groups(
    feet: tuple[str, ...], points: np.ndarray, tolerance_m: float
) -> tuple[list[str], np.ndarray]:
    """Feet that one view shows within ``tolerance_m`` of each other, as one label
    (``"LF/RF"``) at their mean point: their labels would overlap."""
    names: list[list[str]] = []
    members: list[list[np.ndarray]] = []
    for name, point in zip(feet, points, strict=True):
        for k, group in enumerate(members):
            if np.hypot(*(np.mean(group, axis=0) - point)) <= tolerance_m:
                names[k].append(name)
                group.append(point)
                break
        else:
            names.append([name])
            members.append([point])
    return ["/".join(n) for n in names], np.array([np.mean(g, axis=0) for g in members])


def _scale_bar(ax, reference_Nm: float, scale: float) -> None:
    """A bar of ``reference_Nm`` at the diagrams' scale, below the lower left of the data."""
    ax.autoscale_view()
    x0, (y0, y1) = ax.get_xlim()[0], ax.get_ylim()
    length = reference_Nm * scale
    y_bar = y0 - 0.12 * (y1 - y0)  # below the lowest foot labels
    ax.plot([x0, x0 + length], [y_bar, y_bar], color="tab:blue", lw=2.5, solid_capstyle="butt",
            gid="scale-bar")  # fmt: skip
    ax.annotate(f"moment scale: {reference_Nm:g} N m = {1e3 * length:.3g} mm", (x0, y_bar),
                textcoords="offset points", xytext=(0, 4), fontsize=8, color="tab:blue",
                gid="scale-text")  # fmt: skip
    ax.update_datalim([[x0, y_bar - 0.04 * (y1 - y0)]])
    ax.autoscale_view()


def _key(no_stress: bool) -> list:
    """The figure's key: the diagram, a section-less segment, joints and feet."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Patch(facecolor="tab:blue", alpha=0.4, edgecolor="tab:blue",
              label="bending moment |M| = sqrt(My^2 + Mz^2) [N m], on the tension side\n"
                    f"(none where a view shows < {FORESHORTENED:.0%} of a segment)"),
        Line2D([], [], color="0.65", lw=3.5,
               label="segment without section (stiffnesses only): no stress"),
        Line2D([], [], color="k", marker="o", ls="", ms=3, label="joint (segment start)"),
        Line2D([], [], color="k", marker="v", ls="", ms=5, label="foot"),
    ]  # fmt: skip
    if not no_stress:
        handles.insert(1, Line2D([], [], color="0.2", lw=3.5,
                                 label="segment, coloured by its utilisation"))  # fmt: skip
    return handles
