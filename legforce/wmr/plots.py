"""Plots of the stair WMR: forces against the progress angle (like the seed's Figs. 7 and 8),
poses over the climb, the Pareto front."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from legforce.core.io import save_figure_atomic
from legforce.wmr.design import WmrDesign

__all__ = [
    "LINK_SEGMENTS",
    "forces_figure",
    "pareto_figure",
    "plot_forces",
    "plot_pareto",
    "plot_pose_strip",
    "pose_strip_figure",
]


def plot_forces(
    rows: list[dict[str, object]], path: str | Path, design: WmrDesign, progress: str = "theta1"
) -> None:
    """Wheel forces and the friction margin against the state's progress variable
    (``theta1``, or ``theta2`` for states 7 and 10), written atomically as PNG."""
    save_figure_atomic(forces_figure(rows, design, progress), path)


def forces_figure(rows: list[dict[str, object]], design: WmrDesign, progress: str = "theta1"):
    """The figure of :func:`plot_forces` (the caller saves or closes it)."""
    from legforce.core.plotting import legend_outside, pyplot

    plt = pyplot()
    theta = np.degrees([float(r[progress]) for r in rows])  # type: ignore[arg-type]
    fig, (forces_ax, margin_ax) = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    for key in ("F_W1", "N_W1", "F_W2", "N_W2", "F_W3", "N_W3"):
        if key in rows[0]:
            forces_ax.plot(
                theta, [r[key] for r in rows], label=key, ls="-" if key[0] == "N" else "--"
            )
    forces_ax.set_xlabel(f"{progress} [deg]")
    forces_ax.set_ylabel("force [N]")
    forces_ax.set_title("wheel forces (N: normal, solid; F: friction, dashed)", fontsize=10)
    legend_outside(forces_ax, side="below", ncol=3)
    forces_ax.grid(alpha=0.3)
    margin_ax.plot(theta, [r["margin"] for r in rows], color="k", label="mu N - F")
    margin_ax.axhline(0.0, color="tab:red", lw=1, label="0: the wheel slides below")
    margin_ax.set_xlabel(f"{progress} [deg]")
    margin_ax.set_ylabel("friction margin mu N - F [N]")
    margin_ax.set_title("friction margin of the wheel not at its friction limit", fontsize=10)
    legend_outside(margin_ax, side="below", ncol=2)
    margin_ax.grid(alpha=0.3)
    fig.suptitle(f"{design.name} (mu {design.mu:g}): state {rows[0]['state']}", fontsize=11)
    return fig


def plot_pareto(
    objectives: np.ndarray,
    compromise: np.ndarray | None,
    path: str | Path,
    title: str = "stair WMR",
) -> None:
    """Pairwise scatter of the Pareto front's objectives OF1..OF4 [N], the compromise marked,
    headed by ``title`` (e.g. the base design's name)."""
    save_figure_atomic(pareto_figure(objectives, compromise, title), path)


def pareto_figure(objectives: np.ndarray, compromise: np.ndarray | None, title: str = "stair WMR"):
    """The figure of :func:`plot_pareto` (the caller saves or closes it); one key for all
    panels, below them."""
    from legforce.core.plotting import LEGEND_FONTSIZE, pyplot

    plt = pyplot()
    k = objectives.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    cols = min(3, len(pairs))
    rows = int(np.ceil(len(pairs) / cols))
    fig, axes = plt.subplots(
        rows, cols, figsize=(4 * cols, 3.4 * rows + 0.6), squeeze=False, layout="constrained"
    )
    for ax, (i, j) in zip(axes.ravel(), pairs, strict=False):
        ax.scatter(objectives[:, i], objectives[:, j], s=14, label="Pareto front")
        if compromise is not None:
            ax.scatter(
                [compromise[i]],
                [compromise[j]],
                marker="*",
                s=150,
                color="tab:red",
                label="compromise",
            )
        ax.set_xlabel(f"OF{i + 1} [N]")
        ax.set_ylabel(f"OF{j + 1} [N]")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(pairs) :]:
        ax.axis("off")
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=LEGEND_FONTSIZE)
    fig.suptitle(f"{title}: Pareto front of the friction margins OF1..OF4 (maximised)")
    return fig


#: the segments that draw the linkage: link 1 (A, B, P, Q), link 2 (Q, C, R), link 3 (R, S) and
#: the body (S, P, G)
LINK_SEGMENTS = (
    ("A", "B"),
    ("B", "P"),
    ("P", "A"),
    ("P", "Q"),
    ("Q", "C"),
    ("Q", "R"),
    ("C", "R"),
    ("R", "S"),
    ("S", "P"),
    ("S", "G"),
    ("G", "P"),
)


def plot_pose_strip(design: WmrDesign, profile, poses, path: str | Path) -> None:
    """A strip of poses over the climb (``(label, WmrPose)`` pairs, e.g.
    :func:`legforce.wmr.climb.climb_poses`) on the stair."""
    save_figure_atomic(pose_strip_figure(design, profile, poses), path)


def pose_strip_figure(design: WmrDesign, profile, poses):
    """The figure of :func:`plot_pose_strip` (the caller saves or closes it)."""
    from legforce.core.plotting import legend_outside, pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(11, 4), layout="constrained")
    end = profile.riser_s(profile.steps - 1) + profile.tread_length_m
    s = np.linspace(profile.riser_s(0) - 0.7, end + 0.3, 600)
    ax.plot(s, [profile.surface_height(v) for v in s], color="0.3", lw=1.5, label="stair")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    seen: dict[str, str] = {}
    for name, pose in poses:
        if name not in seen:
            seen[name] = colours[len(seen) % len(colours)]
            label = name
        else:
            label = None
        colour = seen[name]
        for a, b in LINK_SEGMENTS:
            pa, pb = getattr(pose, a), getattr(pose, b)
            ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color=colour, lw=1, alpha=0.8, label=label)
            label = None
        for axle in (pose.A, pose.B, pose.C):
            ax.add_patch(plt.Circle(tuple(axle), design.R, fill=False, color=colour, lw=0.8))
    ax.set_aspect("equal")
    ax.set_xlabel("distance along the stair [m]")
    ax.set_ylabel("height [m]")
    riser_mm = 1000 * profile.riser_height_m
    ax.set_title(f"{design.name} on a {riser_mm:.0f} mm riser: poses over the climb", fontsize=10)
    legend_outside(ax, title="links and wheels", title_fontsize=8)
    return fig
