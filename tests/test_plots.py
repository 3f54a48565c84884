"""Structure of the plots (not pixels): units on every axis, titles naming robot and terrain,
colour keys where colours mean something, keys outside the data area, a force scale that
matches the arrows, foot labels that do not overlap."""

from __future__ import annotations

import dataclasses
import re
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from helpers import run_cli
from matplotlib.patches import Rectangle
from matplotlib.quiver import Quiver, QuiverKey

from legforce import load_terrain
from legforce.core.plotting import foot_label_offsets, reference_value
from legforce.forces.solution import foot_state
from legforce.gait import GaitParameters, analyse_gait
from legforce.report.gait import gait_figures
from legforce.report.stance import compare_methods, report_figures
from legforce.stance.placement import place

UNIT = re.compile(r"\[[^\]]+\]")  # "[N]", "[m]", "[N m]", "[-]"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def data_axes(fig):
    """The visible axes of ``fig`` that show data (not colour bars)."""
    return [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]


def heading(fig) -> str:
    """The figure's title text: the suptitle and every axes title."""
    titles = [fig.get_suptitle()] + [ax.get_title() for ax in fig.axes]
    return "\n".join(t for t in titles if t)


def assert_units(fig, categorical_x: bool = False) -> None:
    """Every data axes has a y label with a unit in brackets and an x label with a unit (or a
    non-empty one on a categorical axis), or shares its x axis with one that has."""
    axes = data_axes(fig)
    assert axes
    for ax in axes:
        assert UNIT.search(ax.get_ylabel()), f"y label without unit: {ax.get_ylabel()!r}"
        labelled = [
            a for a in ax.get_shared_x_axes().get_siblings(ax) if a.get_visible() and a.get_xlabel()
        ]
        assert labelled, f"no x label on {ax.get_title()!r} or its shared axes"
        for a in labelled:
            assert categorical_x or UNIT.search(a.get_xlabel()), a.get_xlabel()


def legends(fig):
    out = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    return out + list(fig.legends)


def assert_legends_outside(fig) -> None:
    """At least one legend, and no legend's box meets any data axes' box."""
    fig.canvas.draw()  # runs the layout engine
    renderer = fig.canvas.get_renderer()
    found = legends(fig)
    assert found, "no legend"
    for legend in found:
        box = legend.get_window_extent(renderer)
        for ax in data_axes(fig):
            assert not box.overlaps(ax.get_window_extent(renderer)), (
                f"legend {[t.get_text() for t in legend.get_texts()]} covers {ax.get_title()!r}"
            )


def legend_labels(fig) -> list[str]:
    return [t.get_text() for legend in legends(fig) for t in legend.get_texts()]


@pytest.fixture(scope="module")
def rubble_report(hexapod):
    comparison = compare_methods(place(hexapod, load_terrain("rubble")))
    return comparison, comparison.solutions["flexibility"]


@pytest.fixture(scope="module")
def stairs_report(hexapod):
    comparison = compare_methods(place(hexapod, load_terrain("stairs"), at_xy=(0.7, 0.0)))
    return comparison, comparison.solutions["flexibility"]


@pytest.mark.parametrize("case", ["rubble_report", "stairs_report"])
def test_report_figures_have_units_titles_and_keys_outside(case, request):
    comparison, main = request.getfixturevalue(case)
    terrain = comparison.placement.surface.name
    figures = report_figures(comparison, main)
    assert set(figures) == {"top_view.png", "side_view.png", "friction_use.png",
                            "forces_by_method.png"}  # fmt: skip
    for name, fig in figures.items():
        assert_units(fig, categorical_x=name in ("friction_use.png", "forces_by_method.png"))
        title = heading(fig)
        assert "hexapod" in title and terrain in title, title
        if name != "forces_by_method.png":  # the one plot of every method names none
            assert "flexibility" in title, title
        assert_legends_outside(fig)
    assert set(legend_labels(figures["forces_by_method.png"])) == set(comparison.solutions)


@pytest.mark.parametrize("view", ["side_view.png", "top_view.png"])
def test_force_arrows_have_a_scale_that_matches_them(rubble_report, view):
    comparison, main = rubble_report
    fig = report_figures(comparison, main)[view]
    (ax,) = data_axes(fig)
    keys = [a for a in ax.artists if isinstance(a, QuiverKey)]
    assert len(keys) == 1, "no reference arrow"
    texts = [t.get_text() for t in ax.texts]
    scale = [re.fullmatch(r"([\d.eE+-]+) N = ([\d.eE+-]+) m", t) for t in texts]
    (match,) = [m for m in scale if m]
    reference_N, reference_m = float(match[1]), float(match[2])
    assert reference_N > 0
    key_length_m = keys[0].U  # the reference arrow, in the arrows' data units [m]
    assert key_length_m == pytest.approx(reference_m, rel=5e-3)
    (arrows,) = [c for c in ax.collections if isinstance(c, Quiver)]
    i, j = (0, 2) if view == "side_view.png" else (0, 1)
    forces = main.forces_world[:, [i, j]]
    drawn = np.column_stack([arrows.U, arrows.V])
    # the arrows are the forces at the printed scale (3 significant digits)
    np.testing.assert_allclose(
        drawn, forces * reference_m / reference_N, rtol=5e-3, atol=5e-3 * np.abs(drawn).max()
    )
    # the reference arrow is a round value no longer than the longest arrow
    assert reference_N <= np.abs(forces).max()


@pytest.fixture(scope="module")
def slope_report(hexapod, slope):
    comparison = compare_methods(place(hexapod, slope))
    return comparison, comparison.solutions["flexibility"]


@pytest.mark.parametrize("case", ["rubble_report", "stairs_report", "slope_report"])
@pytest.mark.parametrize("view", ["side_view.png", "top_view.png"])
def test_foot_labels_do_not_overlap_and_stay_inside(case, view, request):
    comparison, main = request.getfixturevalue(case)
    fig = report_figures(comparison, main)[view]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (ax,) = data_axes(fig)
    names = {f.name for f in main.feet}
    boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_text() in names]
    assert len(boxes) == len(names)
    frame = ax.get_window_extent(renderer)
    for box in boxes:  # inside the axes: not over the frame, the title or the tick labels
        assert (
            frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 <= box.y1 <= frame.y1
        )
    for a in range(len(boxes)):
        for b in range(a + 1, len(boxes)):
            assert not boxes[a].overlaps(boxes[b])


def test_friction_use_bars_have_a_colour_key_and_a_labelled_limit(rubble_report):
    comparison, main = rubble_report
    lifted = dataclasses.replace(
        main.feet[0], N=-1.0, friction_use=np.inf, slip=False, lift_off=True
    )
    main = dataclasses.replace(main, feet=(lifted, *main.feet[1:]))
    fig = report_figures(comparison, main)["friction_use.png"]
    (ax,) = data_axes(fig)
    (legend,) = legends(fig)
    key = {t.get_text(): h for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)}
    by_state = {}
    for label, handle in key.items():
        for state, word in (("ok", "holds"), ("slip", "slips"), ("lift-off", "lifts off")):
            if label.startswith(word):
                by_state[state] = handle.get_facecolor()
    assert set(by_state) == {"ok", "slip", "lift-off"}
    assert any("limit" in label and "1" in label for label in key)
    assert any(line.get_ydata()[0] == 1.0 for line in ax.get_lines())
    bars = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(bars) == len(main.feet)
    states = [foot_state(f) for f in main.feet]
    assert states[0] == "lift-off" and {"ok", "slip"} <= set(states)  # rubble: LM, RM slip
    for bar, state in zip(bars, states, strict=True):
        assert bar.get_facecolor() == pytest.approx(by_state[state])
    assert "lift-off" in [t.get_text() for t in ax.texts]
    assert_legends_outside(fig)


def test_foot_state_follows_the_solution_flags():
    assert foot_state(SimpleNamespace(N=-1.0, slip=False, lift_off=True)) == "lift-off"
    assert foot_state(SimpleNamespace(N=0.0, slip=True, lift_off=False)) == "slip"
    assert foot_state(SimpleNamespace(N=2.0, slip=True, lift_off=False)) == "slip"
    assert foot_state(SimpleNamespace(N=2.0, slip=False, lift_off=False)) == "ok"


def test_reference_value_is_round_and_below_half_the_largest():
    for largest in (0.37, 1.0, 9.99, 24.4, 64.2, 1234.0):
        value = reference_value(largest)
        mantissa = value / 10 ** np.floor(np.log10(value))
        assert mantissa == pytest.approx(round(mantissa)) and round(mantissa) in (1, 2, 5)
        assert 0.2 * largest <= value <= 0.5 * largest
    assert reference_value(0.0) == 1.0 and reference_value(np.nan) == 1.0


def test_side_view_labels_of_coinciding_feet_go_to_opposite_sides():
    points = np.array([[0.35, 0.0], [0.35, 0.0]])
    (left, ha_left, _), (right, ha_right, _) = foot_label_offsets(points, np.array([1.0, -1.0]))
    assert left[0] < 0 < right[0] and (ha_left, ha_right) == ("right", "left")


@pytest.fixture(scope="module")
def tripod(hexapod):
    parameters = GaitParameters(instants=12, cycles=2)
    return analyse_gait(hexapod, load_terrain("wavy"), "tripod", parameters)


@pytest.fixture(scope="module")
def waved(quadruped):
    return analyse_gait(quadruped, load_terrain("flat"), "wave", GaitParameters(cycles=2))


@pytest.mark.parametrize(
    ("case", "robot", "terrain"), [("tripod", "hexapod", "wavy"), ("waved", "quadruped", "flat")]
)
def test_gait_figures_have_units_titles_and_keys_outside(case, robot, terrain, request):
    instants = request.getfixturevalue(case)
    model = request.getfixturevalue(robot)
    gait = "tripod" if case == "tripod" else "wave"
    figures = gait_figures(instants, model, f"{robot} on {terrain}: {gait} gait")
    assert set(figures) == {"gait_time_series.png", "gait_top_view.png", "gait_joint_torques.png"}
    for fig in figures.values():
        assert_units(fig)
        title = heading(fig)
        assert robot in title and terrain in title and gait in title, title
        assert_legends_outside(fig)
    series = legend_labels(figures["gait_time_series.png"])
    assert set(model.foot_names) <= set(series)
    torques = figures["gait_joint_torques.png"]
    assert set(model.joint_names) <= set(legend_labels(torques))
    assert any(label.startswith("effort limit") for label in legend_labels(torques))


def test_gait_top_view_keys_polygons_footholds_and_time(tripod, hexapod):
    fig = gait_figures(tripod, hexapod)["gait_top_view.png"]
    assert "hexapod" in heading(fig) and "wavy" in heading(fig)  # the default title
    labels = legend_labels(fig)
    for needle in ("support polygon", "centre of mass path", "footholds"):
        assert any(needle in label for label in labels), (needle, labels)
    (colour_bar,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert UNIT.search(colour_bar.get_ylabel()) and "time" in colour_bar.get_ylabel()
    (ax,) = data_axes(fig)
    rings = [line for line in ax.get_lines() if line.get_label().startswith("_")]
    assert len(rings) >= 4  # the tripod's alternating support triangles, two cycles
    # each polygon's colour is the colour bar's colour of the time it starts, in time order
    times = np.array([i.time for i in tripod])
    assert colour_bar.get_ylim() == pytest.approx((times.min(), times.max()))
    (coloured,) = [c for c in ax.collections if c.get_array() is not None]  # the time-coloured
    starts = []
    for ring in rings:
        colour = np.array(matplotlib.colors.to_rgba(ring.get_color()))
        match = [t for t in times if np.allclose(coloured.to_rgba(t), colour)]
        assert match, "a polygon colour that is no time of the colour bar"
        starts.append(match[0])
    assert starts == sorted(starts) and len(set(starts)) == len(starts)


def test_cli_gait_passes_robot_terrain_and_gait_to_the_plots(tmp_path, capsys, monkeypatch):
    import legforce.report.gait

    titles = []
    original = legforce.report.gait.gait_figures

    def spy(instants, robot, title=None):
        titles.append(title)
        return original(instants, robot, title)

    monkeypatch.setattr(legforce.report.gait, "gait_figures", spy)
    code, _, err = run_cli(capsys, "gait", "hexapod", "--terrain", "wavy", "--gait", "tripod",
                           "--instants", "8", "-o", str(tmp_path / "g"))  # fmt: skip
    assert code == 0, err
    assert len(titles) == 1
    assert all(word in titles[0] for word in ("hexapod", "wavy", "tripod", "flexibility"))


def test_wmr_figures_have_units_titles_and_keys_outside(wmr_design, stair_profile):
    from dataclasses import replace

    from legforce.wmr.climb import climb, climb_poses
    from legforce.wmr.kinematics import STATES
    from legforce.wmr.kinetics import sweep_forces
    from legforce.wmr.plots import forces_figure, pareto_figure, pose_strip_figure

    theta = np.radians(np.arange(0.0, 31.0, 5.0))
    rows = [r.to_row() for r in sweep_forces(wmr_design, stair_profile, STATES["1"], theta)]
    fig = forces_figure(rows, wmr_design)
    assert_units(fig)
    assert wmr_design.name in heading(fig) and "state 1" in heading(fig)
    assert_legends_outside(fig)
    objectives = np.array([[9.0, 2.0, 16.0, 41.0], [10.0, 1.0, 15.0, 44.0], [8.0, 3.0, 17, 40]])
    fig = pareto_figure(objectives, objectives[0], title=wmr_design.name)
    assert_units(fig)
    assert wmr_design.name in heading(fig)
    assert_legends_outside(fig)
    one_step = replace(stair_profile, steps=1)
    poses = climb_poses(climb(wmr_design, one_step, 0.7))
    fig = pose_strip_figure(wmr_design, one_step, poses)
    assert_units(fig)
    assert wmr_design.name in heading(fig) and "riser" in heading(fig)
    assert_legends_outside(fig)
