"""The command line under hostile input: option values starting with '-', non-finite numbers,
counts beyond their bounds, outputs that would overwrite inputs or cannot be written, progress
lines off a terminal, help texts and the one message style."""

from __future__ import annotations

import argparse
import importlib
import io
import json
import logging
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml

from legforce.cli import common
from legforce.cli.app import build_parser
from legforce.core.errors import InputError, LegforceWarning
from legforce.core.library import data_dir


def one_line_error(code: int, out: str, err: str, *needles: str) -> None:
    """Exit 2, nothing on stdout, one stderr line naming every needle, no traceback."""
    assert code == 2, err
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)


# -- 1. option values starting with '-' -----------------------------------------------------------
def test_every_value_option_takes_a_value_starting_with_minus():
    parser = build_parser()
    valued, flags = common._option_kinds(parser)
    assert valued and not valued & flags  # no name is a flag in one command, valued in another
    for option in sorted(valued):
        joined = common.join_option_values(parser, ["x", option, "-1,2", "y"])
        assert joined == ["x", f"{option}=-1,2", "y"], option


@pytest.mark.parametrize(
    ("argv", "attribute", "expected"),
    [
        (["place", "hexapod", "--terrain", "flat", "--at", "-0.1,0.2"], "at", "-0.1,0.2"),
        (["place", "hexapod", "--terrain", "flat", "--yaw", "-1e-3"], "yaw", -1e-3),
        (["solve", "hexapod", "--terrain", "flat", "--load", "-5,0,0@0,0,0"], "load", None),
        (["place", "hexapod", "--terrain", "flat", "--joints", "-x=1"], "joints", "-x=1"),
        (
            ["wmr", "forces", "d", "--stair", "s", "--state", "1", "--theta1", "-30:0:5"],
            "theta1",
            "-30:0:5",
        ),
        (["gait", "hexapod", "--terrain", "flat", "--gait", "wave", "-o", "-d"], "output", "-d"),
    ],
)
def test_negative_values_reach_their_option(argv, attribute, expected):
    parser = build_parser()
    args = parser.parse_args(common.join_option_values(parser, argv))
    value = getattr(args, attribute)
    assert value == (expected if expected is not None else argv[-1])


@pytest.mark.parametrize("option", ["--terrain-stiffness", "--terrain-stiff"])
def test_a_negative_value_reaches_its_option_and_is_refused_there(capsys, option):
    # a stiffness is positive: the option's type refuses -1 (not argparse's "expected one
    # argument", which a value starting with '-' would get without the joining)
    code, out, err = run_cli(capsys, "solve", *STANCE_ARGS, option, "-1,2")
    one_line_error(code, out, err, "argument --terrain-stiffness: terrain stiffness", "'-1'")


def test_stdout_dash_and_missing_values_are_left_to_argparse(capsys):
    parser = build_parser()
    argv = ["place", "hexapod", "--terrain", "flat", "-o", "-", "--at", "--json"]
    assert common.join_option_values(parser, argv) == argv
    code, out, err = run_cli(capsys, "place", "hexapod", "--terrain", "flat", "--at", "--json")
    one_line_error(code, out, err, "--at", "expected one argument")
    code, out, _ = run_cli(capsys, "place", "hexapod", "--terrain", "flat", "-o", "-")
    assert code == 0 and json.loads(out)["robot"] == "hexapod"


def test_a_negative_centroid_places_the_stance_there(capsys):
    code, out, err = run_cli(
        capsys, "place", "hexapod", "--terrain", "flat", "--at", "-0.1,0.2", "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    support = np.array([f["point"][:2] for f in doc["feet"] if f["support"]])
    span = np.ptp(support, axis=0).max()  # the stance's size [m]
    assert np.allclose(support.mean(axis=0), [-0.1, 0.2], atol=1e-9 * span)


#: ``wmr forces`` of the shipped stair WMR on the shipped stairs
WMR_FORCES = ["wmr", "forces", "stair_wmr", "--stair", "stairs"]


def test_a_negative_theta1_range_runs(capsys):
    code, out, err = run_cli(capsys, *WMR_FORCES, "--state", "1", "--theta1", "-10:0:5", "--json")
    assert code == 0, err
    assert np.allclose([r["theta1"] for r in json.loads(out)], np.radians([-10, -5, 0]))


STANCE_ARGS = ["hexapod", "--terrain", "flat"]


# -- 2. non-finite and out-of-range numbers, empty values -----------------------------------------
STANCE = ["hexapod", "--terrain", "flat"]
GAIT = ["gait", "hexapod", "--terrain", "flat", "--gait", "tripod", "-o", "unused"]


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["overturn", *STANCE, "--speed", "inf"], "--speed"),
        (["overturn", *STANCE, "--speed", "0"], "--speed"),
        (["overturn", *STANCE, "--step", "nan"], "--step"),
        (["overturn", *STANCE, "--tilt-limit", "nan"], "--tilt-limit"),
        (["overturn", *STANCE, "--tilt-limit", "90"], "--tilt-limit"),
        (["overturn", *STANCE, "--tilt-limit", "1.6rad"], "--tilt-limit"),
        (["place", *STANCE, "--yaw", "10grad"], "--yaw"),
        (["place", *STANCE, "--yaw", "nan"], "--yaw"),
        (["place", *STANCE, "--yaw", "-inf"], "--yaw"),
        (["place", *STANCE, "--base-height", "-0.1"], "--base-height"),
        (["solve", *STANCE, "--base-height", "inf"], "--base-height"),
        ([*GAIT, "--step-length", "nan"], "--step-length"),
        ([*GAIT, "--step-height", "inf"], "--step-height"),
        ([*GAIT, "--speed", "inf"], "--speed"),
        ([*GAIT, "--duty", "1"], "--duty"),
        ([*GAIT, "--shift-margin", "nan"], "--shift-margin"),
        ([*GAIT, "--tilt", "inf"], "--tilt"),
        (["wmr", "climb", "stair_wmr", "--stair", "stairs", "--mu", "nan"], "--mu"),
        (["wmr", "max-step", "stair_wmr", "--stair", "stairs", "--mu", "inf"], "--mu"),
        (
            ["wmr", "optimize", "stair_wmr", "--stair", "stairs", "-o", "x", "--spread", "inf"],
            "--spread",
        ),
        (
            ["wmr", "optimize", "stair_wmr", "--stair", "stairs", "-o", "x", "--seed", "-1"],
            "--seed",
        ),
    ],
)
def test_non_finite_or_unphysical_numbers_are_refused(capsys, argv, option):
    one_line_error(*run_cli(capsys, *argv), f"argument {option}")


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["place", *STANCE, "--at", ""], "--at"),
        (["place", *STANCE, "--at="], "--at"),
        (["place", *STANCE, "--support", ""], "--support"),
        (["place", *STANCE, "--support", "LF,,RF"], "--support"),
        (["place", *STANCE, "--joints", ""], "--joints"),
        (["place", *STANCE, "--joints", "x=nan"], "--joints"),
        (["solve", *STANCE, "--load", ""], "--load"),
        (["solve", *STANCE, "--load", "nan,0,0@0,0,0"], "--load"),
        (["solve", *STANCE, "--terrain-stiffness", "-1,2"], "--terrain-stiffness"),
        (["place", *STANCE, "-o", ""], "-o"),
    ],
)
def test_empty_and_bad_list_values_are_refused(capsys, argv, option):
    one_line_error(*run_cli(capsys, *argv), option)


# -- 3. counts with upper bounds, checked before any work ---------------------------------------
OPTIMIZE = ["wmr", "optimize", "no-such-design", "--stair", "stairs", "-o", "unused"]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        (["solve", *STANCE, "--facets", "100000"], ["--facets", str(common.MAX_FACETS)]),
        (["solve", *STANCE, "--facets", "2"], ["--facets"]),
        ([*GAIT, "--instants", "100000"], ["--instants"]),
        ([*GAIT, "--steps", "1000000"], ["--steps"]),
        ([*OPTIMIZE, "--workers", "0"], ["--workers"]),
        ([*OPTIMIZE, "--workers", "100000"], ["--workers", str(common.MAX_WORKERS)]),
        ([*OPTIMIZE, "--weights", "0"], ["--weights"]),
        ([*OPTIMIZE, "--weights", str(common.MAX_WEIGHTS + 1)], ["--weights"]),
        ([*OPTIMIZE, "--population", "4"], ["--population"]),
        ([*OPTIMIZE, "--generations", "0"], ["--generations"]),
        ([*OPTIMIZE, "--initial", "1"], ["--initial"]),
    ],
)
def test_counts_outside_their_bounds_are_refused(capsys, argv, needles):
    one_line_error(*run_cli(capsys, *argv), *needles)


def test_count_products_are_checked_before_loading_anything(capsys):
    # the robot and design names do not exist: the count is refused first, before any work
    instants = common.MAX_GAIT_INSTANTS // 4 + 1
    argv = ["gait", "no-such-robot", "--terrain", "flat", "--gait", "wave", "-o", "unused"]
    code, out, err = run_cli(capsys, *argv, "--instants", str(instants), "--steps", "4")
    one_line_error(code, out, err, "--instants", "--steps", str(common.MAX_GAIT_INSTANTS))
    code, out, err = run_cli(capsys, *OPTIMIZE, "--population", "1000", "--generations", "1000")
    one_line_error(code, out, err, "--population", str(common.MAX_EVALUATIONS))
    argv = ["wmr", "forces", "no-such-design", "--stair", "stairs", "--state", "1"]
    code, out, err = run_cli(capsys, *argv, "--theta1", "0:720:0.01")  # 72001 samples
    one_line_error(code, out, err, "--theta1", str(common.MAX_THETA_SAMPLES))


def test_the_largest_allowed_counts_parse():
    parser = build_parser()
    args = parser.parse_args(["solve", *STANCE, "--facets", str(common.MAX_FACETS)])
    assert args.facets == common.MAX_FACETS
    args = parser.parse_args([*GAIT, "--instants", str(common.MAX_GAIT_INSTANTS)])
    assert args.instants == common.MAX_GAIT_INSTANTS
    args = parser.parse_args([*OPTIMIZE, "--workers", str(common.MAX_WORKERS)])
    assert args.workers == common.MAX_WORKERS


def optimize_module():
    """The module ``legforce.wmr.optimize`` (the package attribute is the function)."""
    importlib.import_module("legforce.wmr.optimize")
    return sys.modules["legforce.wmr.optimize"]


# -- 4. outputs never overwrite inputs and never traceback ----------------------------------------
@pytest.fixture
def inputs(tmp_path):
    """Copies of the shipped stair-WMR design, the stairs and the hexapod in ``tmp_path``."""
    design = tmp_path / "design.yaml"
    shutil.copy(data_dir("robots") / "stair_wmr.yaml", design)
    stairs = tmp_path / "stairs.yaml"
    shutil.copy(data_dir("terrain") / "stairs.yaml", stairs)
    return design, stairs


def unchanged(*paths: Path):
    """Context: the files' bytes before and after are equal."""

    class Check:
        def __enter__(self):
            self.before = [p.read_bytes() for p in paths]

        def __exit__(self, *exc):
            assert [p.read_bytes() for p in paths] == self.before

    return Check()


@pytest.mark.parametrize("which", [0, 1])
def test_wmr_forces_plot_never_overwrites_an_input(capsys, inputs, which):
    design, stairs = inputs
    argv = ["wmr", "forces", str(design), "--stair", str(stairs), "--state", "1"]
    with unchanged(design, stairs):
        code, out, err = run_cli(capsys, *argv, "--theta1", "0:10:5", "--plot", str(inputs[which]))
    one_line_error(code, out, err, "--plot", "input file")


@pytest.mark.parametrize("kind, name", [("robots", "stair_wmr"), ("terrain", "stairs")])
def test_outputs_never_overwrite_an_input_given_by_shipped_name(capsys, kind, name):
    shipped_file = data_dir(kind) / f"{name}.yaml"
    argv = ["wmr", "forces", "stair_wmr", "--stair", "stairs", "--state", "1", "--theta1"]
    with unchanged(shipped_file):
        code, out, err = run_cli(capsys, *argv, "0:10:5", "--plot", str(shipped_file))
    one_line_error(code, out, err, "--plot", "input file")
    with unchanged(shipped_file):
        code, out, err = run_cli(capsys, *argv, "0:10:5", "-o", str(shipped_file))
    one_line_error(code, out, err, "-o", "input file")


def test_wmr_forces_plot_and_json_must_differ(capsys, tmp_path):
    png = str(tmp_path / "p.png")
    argv = ["wmr", "forces", "stair_wmr", "--stair", "stairs", "--state", "1", "--theta1"]
    one_line_error(*run_cli(capsys, *argv, "0:10:5", "--plot", png, "-o", png), "--plot", "-o")


def test_gait_folder_never_overwrites_its_robot(capsys, tmp_path):
    robot = write_yaml(tmp_path / "gait.json", shipped("robots", "hexapod"))
    with unchanged(robot):
        code, out, err = run_cli(
            capsys, "gait", str(robot), "--terrain", "flat", "--gait", "tripod", "-o", str(tmp_path)
        )
    one_line_error(code, out, err, "-o", "gait.json")


def test_report_folder_never_overwrites_its_robot(capsys, tmp_path):
    robot = write_yaml(tmp_path / "report.json", shipped("robots", "hexapod"))
    with unchanged(robot):
        code, out, err = run_cli(
            capsys, "report", str(robot), "--terrain", "flat", "-o", str(tmp_path)
        )
    one_line_error(code, out, err, "-o", "report.json")


def test_optimize_folder_never_overwrites_its_base_design(capsys, tmp_path):
    base = tmp_path / "compromise.yaml"
    shutil.copy(data_dir("robots") / "stair_wmr.yaml", base)
    with unchanged(base):
        code, out, err = run_cli(
            capsys, "wmr", "optimize", str(base), "--stair", "stairs", "-o", str(tmp_path)
        )
    one_line_error(code, out, err, "-o", "compromise.yaml")


def test_blocked_output_paths_are_one_line(capsys, tmp_path, inputs):
    design, _ = inputs
    a_file = str(design)
    cases = [
        (["place", *STANCE, "-o", f"{a_file}/x.json"], "is a file"),
        (["place", *STANCE, "-o", str(tmp_path)], "is a folder"),
        (["gait", *STANCE, "--gait", "tripod", "-o", a_file], "not a folder"),
        (["report", *STANCE, "-o", f"{a_file}/sub"], "is a file"),
        (["schema", "robot", "-o", str(tmp_path)], "is a folder"),
        (["export-urdf", "hexapod", "-o", f"{a_file}/h.urdf"], "is a file"),
        ([*WMR_FORCES, "--state", "3-1", "--plot", f"{a_file}/p.png"], "is a file"),
    ]
    with unchanged(design):
        for argv, needle in cases:
            one_line_error(*run_cli(capsys, *argv), needle)


def test_no_permission_is_refused_before_the_work(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(common.os, "access", lambda *a, **k: False)
    code, out, err = run_cli(capsys, "place", *STANCE, "-o", str(tmp_path / "x.json"))
    one_line_error(code, out, err, "no permission", str(tmp_path))


def test_an_error_while_writing_is_one_line_naming_the_path(capsys, tmp_path, monkeypatch):
    import legforce.core.io

    def refuse(src, dst):
        raise PermissionError(13, "Permission denied", str(dst))

    monkeypatch.setattr(legforce.core.io.os, "replace", refuse)
    target = tmp_path / "x.json"
    code, out, err = run_cli(capsys, "place", *STANCE, "-o", str(target))
    one_line_error(code, out, err, str(target), "Permission denied")
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind


def test_write_atomic_and_save_figure_raise_output_error(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from legforce.core.io import OutputError, save_figure_atomic, write_atomic

    blocker = tmp_path / "file"
    blocker.write_text("keep")
    with pytest.raises(OutputError, match=r"cannot write .*file/x\.json"):
        write_atomic(blocker / "x.json", "{}")
    with pytest.raises(OutputError, match="is a folder"):
        write_atomic(tmp_path, "{}")
    fig = plt.figure()
    with pytest.raises(OutputError, match="cannot write"):
        save_figure_atomic(fig, tmp_path)
    assert not plt.fignum_exists(fig.number)  # closed even when the save fails
    assert issubclass(OutputError, InputError) and blocker.read_text() == "keep"


def test_an_os_error_left_over_is_one_line(capsys, monkeypatch):
    from legforce.cli import stance

    def fail(args):
        raise FileExistsError(17, "File exists", "/some/path")

    monkeypatch.setattr(stance, "_cmd_place", fail)
    one_line_error(*run_cli(capsys, "place", *STANCE), "/some/path", "File exists")

    def fail_without_path(args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(stance, "_cmd_place", fail_without_path)
    code, out, err = run_cli(capsys, "place", *STANCE)
    assert (code, out, err) == (1, "", "legforce place: No space left on device\n")


# -- 5. progress lines when not on a terminal -----------------------------------------------------
class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_line_progress_writes_every_interval_and_at_the_end():
    from legforce.core.progress import line_progress

    clock, out = FakeClock(), io.StringIO()
    report = line_progress("legforce wmr optimize", "designs", out, interval_s=10.0, clock=clock)
    for done, t in ((1, 3.0), (2, 9.9), (3, 10.0), (4, 15.0), (5, 21.0), (6, 23.0)):
        clock.now = 100.0 + t
        report(done, 6)
    report(6, 6)  # a repeated final call writes nothing more
    assert out.getvalue().splitlines() == [
        "legforce wmr optimize: 3/6 designs, 10 s",
        "legforce wmr optimize: 5/6 designs, 21 s",
        "legforce wmr optimize: 6/6 designs, 23 s",
    ]


def test_line_progress_is_silent_for_a_short_run():
    from legforce.core.progress import line_progress

    clock, out = FakeClock(), io.StringIO()
    report = line_progress("legforce gait", "instants", out, interval_s=10.0, clock=clock)
    for done in range(1, 49):
        clock.now += 0.1
        report(done, 48)
    assert out.getvalue() == ""


def test_cli_progress_is_a_bar_on_a_terminal_and_lines_elsewhere(monkeypatch):
    import legforce.core.progress as progress

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    tty, plain = Tty(), io.StringIO()
    monkeypatch.setattr(progress, "PROGRESS_INTERVAL_S", 0.0)
    progress.cli_progress("legforce gait", "instants", tty)(3, 10)
    progress.cli_progress("legforce gait", "instants", plain)(3, 10)
    assert tty.getvalue().startswith("\r[") and "3/10" in tty.getvalue()
    assert plain.getvalue() == "legforce gait: 3/10 instants, 0 s\n"


@pytest.fixture
def fake_climb(monkeypatch):
    """``climb`` replaced by a riser-height test (climbs below 2.5 R), so max_step is fast."""
    importlib.import_module("legforce.wmr.climb")
    climb_module = sys.modules["legforce.wmr.climb"]

    class Result:
        def __init__(self, climbs: bool) -> None:
            self.climbs = climbs
            self.failure = None

    def march(design, profile, mu=None):
        return Result(profile.riser_height_m < 2.5 * design.R)

    monkeypatch.setattr(climb_module, "march", march)


def test_max_step_reports_progress_to_the_end(fake_climb):
    from legforce.terrain.load import load_terrain
    from legforce.wmr.climb import max_step
    from legforce.wmr.design import load_wmr

    design, profile = load_wmr("stair_wmr"), load_terrain("stairs").profile
    calls: list[tuple[int, int]] = []
    found = max_step(design, profile, progress=lambda d, t: calls.append((d, t)))
    assert abs(found.height_m - 2.5 * design.R) <= 1e-4  # the bisection's tolerance [m]
    dones = [d for d, _ in calls]
    assert dones == sorted(dones) and all(d < t for d, t in calls[:-1])
    assert calls[-1][0] == calls[-1][1]  # the last call: done


def test_max_step_prints_progress_lines_off_a_terminal(capsys, monkeypatch, fake_climb):
    import legforce.core.progress as progress

    monkeypatch.setattr(progress, "PROGRESS_INTERVAL_S", 0.0)
    code, out, err = run_cli(capsys, "wmr", "max-step", "stair_wmr", "--stair", "stairs")
    assert code == 0 and "climbs every riser up to" in out
    lines = err.splitlines()
    assert lines and all(line.startswith("legforce wmr max-step: ") for line in lines)
    done, total = lines[-1].split(": ")[1].split()[0].split("/")
    assert done == total  # the final line says it is done


def test_optimize_and_gait_wire_the_progress_lines(capsys, monkeypatch, tmp_path):
    import legforce.core.progress as progress

    monkeypatch.setattr(progress, "PROGRESS_INTERVAL_S", 0.0)

    def optimize(evaluate, bounds, progress=None, **kwargs):
        progress(120, 781)
        raise InputError("stopped by the test")

    monkeypatch.setattr(optimize_module(), "optimize", optimize)
    code, _, err = run_cli(
        capsys, "wmr", "optimize", "stair_wmr", "--stair", "stairs", "-o", str(tmp_path / "o")
    )
    assert code == 2
    assert err.splitlines()[0] == "legforce wmr optimize: 120/781 designs, 0 s"
    code, _, err = run_cli(capsys, *GAIT[:-1], str(tmp_path / "g"), "--instants", "8")
    assert code == 0 and "legforce gait: 8/8 instants" in err


# -- 6. help, descriptions, references, message style ---------------------------------------------
def _parsers(parser: argparse.ArgumentParser, name: str = "legforce"):
    yield name, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child_name, child in action.choices.items():
                yield from _parsers(child, f"{name} {child_name}")


def test_every_command_has_a_description_and_every_option_its_default():
    names = []
    for name, parser in _parsers(build_parser()):
        names.append(name)
        assert parser.description, name
        for action in parser._actions:
            if action.option_strings and action.nargs != 0 and not action.required:
                text = parser.formatter_class(name)._get_help_string(action)
                assert "default" in text, (name, action.option_strings)
    assert {"legforce wmr max-step", "legforce schema", "legforce export-urdf"} <= set(names)


def test_defaults_shown_in_help(capsys):
    for argv, shown in (
        (["solve", "--help"], ["(default: flexibility)", "(default: inner)", "(default: 8)",
                               "(default: min-force)"]),
        (["overturn", "--help"], ["default 10"]),
        (["gait", "--help"], ["(default: 0.04)"]),
        (["wmr", "optimize", "--help"], ["(default: 0)"]),
    ):  # fmt: skip
        code, out, _ = run_cli(capsys, *argv)
        text = " ".join(out.split())  # argparse wraps lines
        assert code == 0 and all(s in text for s in shown), (argv, text)


def test_references_are_pointed_to_and_cite_both_seeds(capsys):
    code, out, _ = run_cli(capsys, "--help")
    assert code == 0 and "docs/references.md" in " ".join(out.split())
    root = Path(__file__).resolve().parent.parent
    text = (root / "docs" / "references.md").read_text()
    for needle in ("Optimal Design of a", "Modular Walking Robots", "seed-math", "Itech", "2007"):
        assert needle in text
    assert "docs/references.md" in (root / "README.md").read_text()


@pytest.mark.filterwarnings("always")  # the suite makes warnings errors; here they are shown
def test_warnings_and_log_lines_share_one_style(capsys, monkeypatch):
    from legforce.cli import stance

    def chatty(args):
        logging.getLogger("legforce.stance.placement").warning("a foot is far\nfrom its foothold")
        warnings.warn("springs turn far", LegforceWarning, stacklevel=1)
        warnings.warn("overflow in exp", RuntimeWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(stance, "_cmd_place", chatty)
    code, _, err = run_cli(capsys, "place", *STANCE)
    assert code == 0
    assert err.splitlines() == [
        "legforce place: warning: a foot is far; from its foothold",
        "legforce place: warning: springs turn far",
        "legforce place: warning: overflow in exp (RuntimeWarning)",
    ]


def test_a_wheeled_robot_given_to_a_walking_command_points_to_wmr(capsys):
    code, out, err = run_cli(capsys, "solve", "stair_wmr", "--terrain", "flat")
    one_line_error(code, out, err, "legforce wmr", "stair_wmr")
    assert "unknown robot kind" not in err


def test_finite_float_bounds():
    check = common.finite_float(0.0, 1.0, low_inclusive=True)
    assert check("0") == 0.0 and check("0.5") == 0.5
    for bad in ("1", "-0.1", "nan", "inf", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            check(bad)
