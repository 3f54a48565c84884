"""Plots of the stair WMR's forces against theta1 (like the seed's Figs. 7 and 8)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from legforce.wmr.design import WmrDesign

__all__ = ["plot_forces"]


def plot_forces(rows: list[dict[str, object]], path: str | Path, design: WmrDesign) -> None:
    """Wheel forces and the friction margin against theta1, written atomically as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    theta = np.degrees([float(r["theta1"]) for r in rows])  # type: ignore[arg-type]
    fig, (forces_ax, margin_ax) = plt.subplots(1, 2, figsize=(11, 4))
    for key in ("F_W1", "N_W1", "F_W2", "N_W2", "F_W3", "N_W3"):
        if key in rows[0]:
            forces_ax.plot(
                theta, [r[key] for r in rows], label=key, ls="-" if key[0] == "N" else "--"
            )
    forces_ax.set_xlabel("theta1 [deg]")
    forces_ax.set_ylabel("force [N]")
    forces_ax.set_title(f"state {rows[0]['state']}: wheel forces ({design.name})")
    forces_ax.legend(fontsize=8)
    forces_ax.grid(alpha=0.3)
    margin_ax.plot(theta, [r["margin"] for r in rows], color="k")
    margin_ax.axhline(0.0, color="tab:red", lw=1)
    margin_ax.set_xlabel("theta1 [deg]")
    margin_ax.set_ylabel("mu N - F [N]")
    margin_ax.set_title("friction margin of the wheel whose friction is not at its limit")
    margin_ax.grid(alpha=0.3)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp.png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        os.replace(tmp, target)
    finally:
        Path(tmp).unlink(missing_ok=True)
        plt.close(fig)
