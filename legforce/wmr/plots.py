"""Plots of the stair WMR: forces against the progress angle (like the seed's Figs. 7 and 8),
poses over the climb, the Pareto front."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from legforce.io import save_figure_atomic
from legforce.wmr.design import WmrDesign

__all__ = ["plot_forces", "plot_pareto", "plot_pose_strip"]


def plot_forces(
    rows: list[dict[str, object]], path: str | Path, design: WmrDesign, progress: str = "theta1"
) -> None:
    """Wheel forces and the friction margin against the state's progress variable
    (``theta1``, or ``theta2`` for states 7 and 10), written atomically as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    theta = np.degrees([float(r[progress]) for r in rows])  # type: ignore[arg-type]
    fig, (forces_ax, margin_ax) = plt.subplots(1, 2, figsize=(11, 4))
    for key in ("F_W1", "N_W1", "F_W2", "N_W2", "F_W3", "N_W3"):
        if key in rows[0]:
            forces_ax.plot(
                theta, [r[key] for r in rows], label=key, ls="-" if key[0] == "N" else "--"
            )
    forces_ax.set_xlabel(f"{progress} [deg]")
    forces_ax.set_ylabel("force [N]")
    forces_ax.set_title(f"state {rows[0]['state']}: wheel forces ({design.name})")
    forces_ax.legend(fontsize=8)
    forces_ax.grid(alpha=0.3)
    margin_ax.plot(theta, [r["margin"] for r in rows], color="k")
    margin_ax.axhline(0.0, color="tab:red", lw=1)
    margin_ax.set_xlabel(f"{progress} [deg]")
    margin_ax.set_ylabel("mu N - F [N]")
    margin_ax.set_title("friction margin of the wheel whose friction is not at its limit")
    margin_ax.grid(alpha=0.3)
    save_figure_atomic(fig, path)


def plot_pareto(objectives: np.ndarray, compromise: np.ndarray | None, path: str | Path) -> None:
    """Pairwise scatter of the Pareto front's objectives OF1..OF4 [N], the compromise marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = objectives.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    cols = min(3, len(pairs))
    rows = int(np.ceil(len(pairs) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.4 * rows), squeeze=False)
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
    axes.ravel()[0].legend(fontsize=8)
    fig.suptitle("stair WMR: Pareto front of the friction margins (maximised)")
    save_figure_atomic(fig, path)


def plot_pose_strip(design: WmrDesign, profile, scans, path: str | Path) -> None:
    """A strip of poses over the climb: a few configurations of every state on the stair."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4))
    s = np.linspace(profile.riser_s(0) - 0.7, profile.riser_s(0) + 0.6, 400)
    ax.plot(s, [profile.surface_height(v) for v in s], color="0.3", lw=1.5)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for n, scan in enumerate(scans):
        chosen = scan.forces[:: max(1, len(scan.forces) // 3)] if scan.forces else ()
        for k, result in enumerate(chosen):
            pose, colour = result.pose, colours[n % len(colours)]
            label = f"state {scan.state}" if k == 0 else None
            for a, b in (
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
            ):
                pa, pb = getattr(pose, a), getattr(pose, b)
                ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color=colour, lw=1, alpha=0.8, label=label)
                label = None
            for axle in (pose.A, pose.B, pose.C):
                ax.add_patch(plt.Circle(tuple(axle), design.R, fill=False, color=colour, lw=0.8))
    ax.set_aspect("equal")
    ax.set_xlabel("along the stair [m]")
    ax.set_ylabel("height [m]")
    ax.set_title(f"{design.name}: poses over the climb")
    ax.legend(fontsize=8, loc="upper left")
    save_figure_atomic(fig, path)
