"""The files of the gravity-compensation cam (:mod:`legforce.leg.cam`): ``cam_profile.csv``,
``cam.json`` (the summary) and ``cam.png``: the cam in link 2's frame with the roller and link 3
at a few angles, BD and the pressure angle, and the drive's gravity moment without the cam
against the residual with it."""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import numpy as np

from legforce.core.errors import NonFiniteResultError
from legforce.core.io import first_non_finite, save_figure_atomic, to_json, write_atomic
from legforce.core.plotting import legend_outside, pyplot
from legforce.leg.cam import CamProfile, cam_summary, profile_csv, solve_cam
from legforce.leg.cam_spec import CamSpec

__all__ = ["CAM_FILES", "plot_cam", "write_cam_outputs"]

log = logging.getLogger(__name__)

#: Files :func:`write_cam_outputs` writes into its folder.
CAM_FILES = ("cam_profile.csv", "cam.json", "cam.png")

#: Roller positions drawn on the cam.
ROLLERS_SHOWN = 5


def _geometry(ax, spec: CamSpec, profile: CamProfile) -> None:
    centre, surface, other = profile.centre_m, profile.surface_m, profile.other_flank_m
    ax.plot(surface[0], surface[1], color="tab:blue", lw=2.0, label="active surface")
    ax.plot(other[0], other[1], color="tab:blue", lw=0.8, ls=":", label="other flank")
    ax.plot(centre[0], centre[1], color="tab:orange", lw=1.0, ls="--", label="roller centre D")
    h = spec.H
    picks = np.linspace(0, len(profile.phi3_rad) - 1, ROLLERS_SHOWN).round().astype(int)
    for k, i in enumerate(picks):
        d = centre[:, i]
        ax.add_patch(pyplot().Circle(d, spec.roller_radius, fill=False, color="tab:green", lw=0.8))
        phi = profile.phi3_rad[i]
        tip = (profile.bd_m[i] + spec.DF) * np.array([math.cos(phi), math.sin(phi)])
        ax.plot([0, tip[0]], [0, tip[1]], color="0.4", lw=0.8, label="link 3" if k == 0 else None)
        ax.plot(
            [tip[0], h[0]],
            [tip[1], h[1]],
            color="tab:red",
            lw=0.6,
            label="spring FH" if k == 0 else None,
        )
    ax.plot([0], [0], "ko", ms=4, label="B")
    ax.plot([h[0]], [h[1]], "k^", ms=5, label="H")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, link 2 [m]")
    ax.set_ylabel("y, link 2 [m]")
    ax.set_title("cam in link 2's frame")
    ax.grid(True, lw=0.3)
    legend_outside(ax, "right")


def plot_cam(spec: CamSpec, profile: CamProfile, path: Path | str) -> None:
    """Write the cam's PNG to ``path`` atomically."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 11.0), layout="constrained")
    _geometry(axes[0], spec, profile)
    phi_deg = np.degrees(profile.phi3_rad)
    ax = axes[1]
    ax.plot(phi_deg, 1e3 * profile.bd_m, color="tab:orange", label="BD [mm]")
    ax.set_xlabel("phi3 [deg]")
    ax.set_ylabel("BD [mm]")
    twin = ax.twinx()
    twin.plot(phi_deg, profile.pressure_angle_deg, color="tab:purple", label="pressure angle")
    twin.set_ylabel("pressure angle [deg]")
    ax.grid(True, lw=0.3)
    ax.set_title("follower position and pressure angle")
    handles = ax.get_legend_handles_labels()[0] + twin.get_legend_handles_labels()[0]
    legend_outside(ax, "right", handles=handles, labels=[h.get_label() for h in handles])
    ax = axes[2]
    ax.plot(phi_deg, profile.moment_without_nm, color="tab:red", label="without cam")
    ax.plot(
        phi_deg,
        profile.moment_spring_only_nm,
        color="tab:green",
        ls="--",
        label="spring, follower locked (no cam)",
    )
    ax.plot(phi_deg, profile.moment_with_nm, color="tab:blue", label="with cam (residual)")
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_xlabel("phi3 [deg]")
    ax.set_ylabel("static drive moment at B [N m]")
    ax.set_title(
        f"largest residual {profile.residual_moment_max_nm:.3g} N m = "
        f"{100 * profile.residual_share:.2g} % of {profile.moment_without_max_nm:.3g} N m"
    )
    ax.grid(True, lw=0.3)
    legend_outside(ax, "right")
    save_figure_atomic(fig, path)


def write_cam_outputs(spec: CamSpec, out_dir: Path | str) -> dict[str, Any]:
    """Solve the cam and write ``cam_profile.csv``, ``cam.json`` (the summary) and ``cam.png``
    into ``out_dir`` atomically; returns the summary.

    Raises
    ------
    CamError
        The cam fails (undercut, stroke, slack spring, pressure angle), naming the angle.
    """
    profile = solve_cam(spec)
    summary = cam_summary(spec, profile)
    bad = first_non_finite(summary)
    if bad is not None:
        raise NonFiniteResultError(f"cam summary: {bad[0]} = {bad[1]}")
    folder = Path(out_dir)
    write_atomic(folder / "cam_profile.csv", profile_csv(profile))
    write_atomic(folder / "cam.json", to_json(summary))
    plot_cam(spec, profile, folder / "cam.png")
    log.info("wrote %s", ", ".join(str(folder / name) for name in CAM_FILES))
    return summary
