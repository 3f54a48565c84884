"""Files of ``legforce wmr simulate``: report JSON, contact forces CSV and PNG, pose strip PNG,
and an animation (a GIF rendered by MuJoCo headless through EGL, else a few PNG frames drawn with
matplotlib from the simulated poses)."""

from __future__ import annotations

import csv
import io
import logging
from pathlib import Path

import numpy as np

from legforce.core.io import save_figure_atomic, to_json, write_atomic
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign
from legforce.wmr.plots import LINK_SEGMENTS
from legforce.wmr.simulate import WHEELS, SimulationResult, import_mujoco

__all__ = ["SIMULATE_FILES", "report", "write_outputs"]

log = logging.getLogger(__name__)

#: files ``wmr simulate`` writes (``frame_*.png`` only when no renderer works)
SIMULATE_FILES = (
    "simulate.json",
    "contacts.csv",
    "contacts.png",
    "poses.png",
    "animation.gif",
    "frame_*.png",
    "robust.json",  # with --robust (legforce.cli.wmr_simulate)
)
_FACES = ("tread", "riser", "nosing")
#: animation frames at most
MAX_FRAMES = 40


def report(result: SimulationResult, comparison: dict[str, object], animation: str) -> dict:
    """The JSON report: outcome, comparison, the model's numbers, units."""
    return {
        "design": result.design,
        "outcome": result.outcome,
        "climbs": result.climbs,
        "steps": result.steps,
        "comparison": comparison,
        "mu": result.mu,
        "wheel_speed_rad_s": result.wheel_speed_rad_s,
        "rim_speed_m_s": result.rim_speed_m_s,
        "timestep_s": result.timestep_s,
        "duration_s": result.duration_s,
        "simulated_s": result.samples[-1].t_s,
        "wall_time_s": result.wall_time_s,
        "samples": len(result.samples),
        "max_closure_residual_m": max(s.closure_m for s in result.samples),
        "pin_range_deg": [
            float(np.degrees(min(s.pin for s in result.samples))),
            float(np.degrees(max(s.pin for s in result.samples))),
        ],
        "model": result.choices,
        "animation": animation,
        "units": {
            "forces": "N",
            "lengths": "m",
            "times": "s",
            "angles": "deg in keys ending _deg, rad otherwise",
            "relative errors": "fraction (0.01 = 1 %)",
        },
    }


def _csv_text(result: SimulationResult) -> str:
    """One row per sample: pose, pin angle, and per wheel and face kind N and F [N]."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["t_s", "x_G_m", "z_G_m", "theta_b_deg", "pin_deg", "theta1_deg", "inertia_ratio"]
    for wheel in WHEELS:
        for face in _FACES:
            header += [f"N_W{wheel}_{face}_N", f"F_W{wheel}_{face}_N"]
        header.append(f"faces_W{wheel}")
    writer.writerow(header)
    for s in result.samples:
        row: list[object] = [
            f"{s.t_s:.4f}",
            f"{s.points['G'][0]:.6f}",
            f"{s.points['G'][1]:.6f}",
            f"{np.degrees(s.theta_b):.4f}",
            f"{np.degrees(s.pin):.4f}",
            f"{np.degrees(s.theta1):.4f}",
            f"{s.inertia_ratio:.5f}",
        ]
        for wheel in WHEELS:
            contacts = s.contacts.get(wheel, ())
            for face in _FACES:
                normal = sum(c.normal_N for c in contacts if c.face == face)
                friction = sum(c.friction_N for c in contacts if c.face == face)
                row += [f"{normal:.4f}", f"{friction:.4f}"]
            row.append(" + ".join(c.label for c in contacts))
        writer.writerow(row)
    return buffer.getvalue()


def _contacts_figure(result: SimulationResult, comparison: dict[str, object]):
    from legforce.core.plotting import legend_outside, pyplot

    plt = pyplot()
    t = result.times()
    fig, (n_ax, f_ax, p_ax) = plt.subplots(3, 1, figsize=(11, 8), sharex=True, layout="constrained")
    for wheel in WHEELS:
        n_ax.plot(t, [s.normal(wheel) for s in result.samples], lw=0.8, label=f"N_W{wheel}")
        f_ax.plot(
            t,
            [sum(c.friction_N for c in s.contacts.get(wheel, ())) for s in result.samples],
            lw=0.8,
            label=f"F_W{wheel}",
        )
    for phase in comparison.get("phases", []):  # type: ignore[union-attr]
        n_ax.axvspan(phase["t_from_s"], phase["t_to_s"], color="tab:green", alpha=0.15)
    n_ax.set_ylabel("normal force [N]")
    n_ax.set_title("normal forces (green: compared with the quasi-static model)", fontsize=10)
    f_ax.set_ylabel("friction force [N]")
    f_ax.set_title("friction along each face's tangent (tread +x, riser +z)", fontsize=10)
    p_ax.plot(t, np.degrees([s.theta_b for s in result.samples]), label="body pitch theta_b")
    p_ax.plot(t, np.degrees([s.pin for s in result.samples]), label="pin theta1 - theta_b")
    p_ax.set_ylabel("angle [deg]")
    p_ax.set_xlabel("time [s]")
    for ax in (n_ax, f_ax, p_ax):
        ax.grid(alpha=0.3)
        legend_outside(ax)
    fig.suptitle(f"{result.design}: MuJoCo contact forces ({result.outcome['result']})")
    return fig


def _draw_stair(ax, profile: StairProfile, x_from: float, x_to: float) -> None:
    s = np.linspace(x_from, x_to, 800)
    ax.plot(s, [profile.surface_height(v) for v in s], color="0.3", lw=1.5, label="stair")


def _draw_pose(ax, plt, sample, radius: float, colour, label=None) -> None:
    pts = sample.points
    for a, b in LINK_SEGMENTS:
        ax.plot([pts[a][0], pts[b][0]], [pts[a][1], pts[b][1]], color=colour, lw=1, label=label)
        label = None
    for axle in ("A", "B", "C"):
        ax.add_patch(plt.Circle(pts[axle], radius, fill=False, color=colour, lw=0.8))


def _extent(result: SimulationResult, radius: float) -> tuple[float, float]:
    xs = np.concatenate([result.point(n)[:, 0] for n in ("A", "C")])
    return float(xs.min() - 2 * radius), float(xs.max() + 2 * radius)


def _poses_figure(result: SimulationResult, design: WmrDesign, profile: StairProfile):
    from legforce.core.plotting import legend_outside, pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(11, 4.5), layout="constrained")
    x_from, x_to = _extent(result, design.R)
    _draw_stair(ax, profile, x_from, x_to)
    count = 8
    picks = np.linspace(0, len(result.samples) - 1, count).round().astype(int)
    cmap = plt.get_cmap("viridis")
    for n, k in enumerate(picks):
        sample = result.samples[k]
        _draw_pose(ax, plt, sample, design.R, cmap(n / (count - 1)), f"t = {sample.t_s:.1f} s")
    ax.set_aspect("equal")
    ax.set_xlabel("x along the stair [m]")
    ax.set_ylabel("height [m]")
    outcome = result.outcome
    ax.set_title(
        f"{design.name}: MuJoCo poses; {outcome['result']} at x = {outcome['x_m']:.3f} m "
        f"(wheel {outcome['wheel']}, {outcome['face']})",
        fontsize=10,
    )
    legend_outside(ax, title="time", title_fontsize=8)
    return fig


def _render_gif(result: SimulationResult, path: Path) -> bool:
    """The animation rendered by ``mujoco.Renderer`` (EGL, headless); False when none works."""
    try:
        from PIL import Image

        mujoco = import_mujoco()

        model = mujoco.MjModel.from_xml_string(result.mjcf)
        data = mujoco.MjData(model)
        renderer = mujoco.Renderer(model, 270, 480)
    except Exception as error:  # no GL context, no PIL: fall back to matplotlib frames
        log.info("no headless renderer (%s): drawing frames with matplotlib", error)
        return False
    picks = np.unique(np.linspace(0, len(result.samples) - 1, MAX_FRAMES).round().astype(int))
    camera = mujoco.MjvCamera()
    camera.azimuth, camera.elevation, camera.distance = 90.0, 0.0, 1.3
    camera.orthographic = 1  # a side view: the stair's profile undistorted
    frames = []
    try:
        for k in picks:
            data.qpos[:] = result.qpos[k]
            mujoco.mj_forward(model, data)
            gx, gz = result.samples[k].points["G"]
            camera.lookat[:] = (gx, 0.0, gz)
            renderer.update_scene(data, camera)
            frames.append(Image.fromarray(renderer.render()))
    finally:
        renderer.close()
    buffer = io.BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:], duration=150)
    write_atomic(path, buffer.getvalue())
    return True


def _matplotlib_frames(
    result: SimulationResult, design: WmrDesign, profile: StairProfile, folder: Path
) -> list[str]:
    from legforce.core.plotting import pyplot

    plt = pyplot()
    x_from, x_to = _extent(result, design.R)
    names = []
    for n, k in enumerate(np.linspace(0, len(result.samples) - 1, 6).round().astype(int)):
        fig, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
        _draw_stair(ax, profile, x_from, x_to)
        _draw_pose(ax, plt, result.samples[k], design.R, "tab:blue")
        ax.set_aspect("equal")
        ax.set_title(f"{design.name}, t = {result.samples[k].t_s:.1f} s", fontsize=10)
        name = f"frame_{n:02d}.png"
        save_figure_atomic(fig, folder / name)
        names.append(name)
    return names


def write_outputs(
    result: SimulationResult,
    comparison: dict[str, object],
    design: WmrDesign,
    profile: StairProfile,
    folder: str | Path,
    animate: bool = True,
) -> dict:
    """Write the report, the CSV, the plots and the animation into ``folder``; returns the
    report."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "contacts.csv", _csv_text(result))
    save_figure_atomic(_contacts_figure(result, comparison), folder / "contacts.png")
    save_figure_atomic(_poses_figure(result, design, profile), folder / "poses.png")
    animation = "none"
    if animate:
        if _render_gif(result, folder / "animation.gif"):
            animation = "animation.gif (MuJoCo Renderer, EGL)"
        else:
            frames = _matplotlib_frames(result, design, profile, folder)
            animation = f"{len(frames)} PNG frames drawn with matplotlib (no headless renderer)"
    doc = report(result, comparison, animation)
    write_atomic(folder / "simulate.json", to_json(doc))
    return doc
