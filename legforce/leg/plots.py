"""Plots of a stance phase: angles, forces and margins against time; margins of several soles."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from legforce.core.io import save_figure_atomic
from legforce.leg.kinetostatics import DRIVE_NAMES
from legforce.leg.step import StepResult

__all__ = ["margins_figure", "plot_step", "step_figure"]


def step_figure(result: StepResult):
    """Three panels: angles [deg], forces [N] and drive moments [N m], margins."""
    from legforce.core.plotting import pyplot

    plt = pyplot()
    k, f = result.kinematics, result.forces
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), layout="constrained")
    for j, name in enumerate(("phi1", "phi2", "phi3")):
        axes[0].plot(k.t, np.degrees(k.phi[j]), label=name)
    axes[0].set(xlabel="t [s]", ylabel="angle [deg]", title="link angles")
    axes[0].legend()
    axes[1].plot(k.t, f.N, label="N")
    axes[1].plot(k.t, f.T, label="T")
    axes[1].plot(k.t, np.hypot(*f.R01), label="|R01|", ls="--")
    axes[1].plot(k.t, np.hypot(*f.R32), label="|R32|", ls=":")
    twin = axes[1].twinx()
    for j, m, style in zip(f.drive_joints, f.drives, ("-", ":"), strict=False):
        twin.plot(k.t, m, color="k", lw=1, ls=style, label=f"{DRIVE_NAMES[j]} (drive at {j})")
    twin.set_ylabel("drive moment [N m]")
    axes[1].set(xlabel="t [s]", ylabel="force [N]", title="ground and pin forces")
    axes[1].legend(loc="upper left")
    twin.legend(loc="upper right")
    axes[2].plot(k.t, result.slip_margin, label="slip margin mu N - |T|")
    axes[2].axhline(0.0, color="k", lw=0.8)
    axes[2].set(xlabel="t [s]", ylabel="slip margin [N]", title=f"margins ({result.ground.name})")
    tip = axes[2].twinx()
    tip.plot(k.t, 1e3 * result.tipping_margin, color="C1", label="tipping margin")
    tip.set_ylabel("tipping margin (P to the sole's end) [mm]")
    axes[2].legend(loc="upper left")
    tip.legend(loc="upper right")
    return fig


def plot_step(result: StepResult, path: str | Path) -> None:
    """:func:`step_figure` written atomically as PNG."""
    save_figure_atomic(step_figure(result), path)


def margins_figure(results: dict[str, list[StepResult]]):
    """Slip margins over the step for each labelled sole, one panel per terrain."""
    from legforce.core.plotting import pyplot

    plt = pyplot()
    labels = list(results)
    terrains = [r.ground.name for r in results[labels[0]]]
    fig, axes = plt.subplots(
        1, len(terrains), figsize=(4.6 * len(terrains), 4), layout="constrained", squeeze=False
    )
    for c, terrain in enumerate(terrains):
        ax = axes[0, c]
        for label in labels:
            r = results[label][c]
            ax.plot(r.kinematics.t, r.slip_margin, label=label)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set(xlabel="t [s]", ylabel="slip margin mu N - |T| [N]", title=terrain)
        ax.legend(fontsize=8)
    return fig
