"""Every numeric option of the command line at 0, -1, tiny, huge, infinite and NaN, and at the
ends of its bound (issue 21, part 4).

The parser tree of ``legforce.cli.app`` is walked: an option that takes a value either has a
numeric type of :mod:`legforce.cli.numbers` (its ``numeric`` attribute: template, example,
bounds) or is listed in :data:`NOT_NUMERIC` with the reason it holds no number; a new option
is therefore covered, or this file fails naming it. Each number of each option (each position
of a comma or colon list) is tried at every value of :data:`VALUES` (an angle's also in
radians: ``1e300rad``) and at its bound's ends, the other numbers at their example. Each run is
in-process, on the cheapest robot and terrain: exit code 0, 1 or 2; a value the option's type
refuses gets argparse's one stderr line naming the option (exit 2); a value it takes may still
be refused by the analysis (a base height the legs cannot reach), in one line; no traceback and
no Python warning (overflow, invalid value) on stderr; and an exit 0 writes only finite numbers
(its JSON, strictly parsed). A refused value never loads anything, so most runs take
milliseconds; the legal values of slow commands run on cheaper ones (:data:`RUNNERS`,
:data:`OWNERS`).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest
from helpers import run_cli

from legforce.cli.app import build_parser
from legforce.cli.numbers import Bound, Numeric

#: an exhaustive sweep: left out of the default run, run by .ci/run (pyproject.toml)
pytestmark = pytest.mark.slow

#: The values every number is tried at (the issue's list).
VALUES = ("0", "-1", "1e-300", "1e300", "inf", "-inf", "nan")

#: Options that take a text holding no number, with the reason; every other option with a value
#: must have a numeric type of legforce.cli.numbers (the parser walk below fails otherwise).
NOT_NUMERIC = {
    "robot": "a shipped robot's name or a description file",
    "terrain": "a shipped terrain's name or a description file",
    "stair": "a stairs terrain's name or file",
    "support": "foot names",
    "solver": "a QP backend's name",
    "load_module": "a module's name",
    "estimate_sections": "a material's name",
    "material": "a material's name",
    "catalogue": "a catalogue file",
    "gait": "a gait's name (size; view and gait have choices)",
    "stances": "a stances file",
    "output": "an output file or folder",
    "plot": "an output PNG file",
    "state": "a climbing state's name (1, 3-1, 3-2, 4, 7, 10), checked against the states",
    "scheduler": "a Dask scheduler's address",
    "limits": "limit names (capacity)",
}

#: Each command's cheapest run ({out}: a fresh folder), the robot's foot and joint that
#: FOOT and JOINT of a template stand for, and the JSON files its exit 0 writes into {out}
#: (stdout is parsed when it is JSON).
COMMANDS: dict[str, tuple[list[str], tuple[str, ...]]] = {
    name: (argv.split(), files)
    for name, argv, files in (
        ("place", "place hexapod --terrain flat --json", ()),
        ("solve", "solve hexapod --terrain flat --json", ()),
        ("stability", "stability hexapod --terrain flat --json", ()),
        ("capacity", "capacity quadruped --terrain flat --json", ()),
        (
            "overturn",
            "overturn quadruped --terrain flat --support RF,LH,RH --joints LH_hip=35,RH_hip=-35 "
            "--json",
            (),
        ),
        ("compare", "compare hexapod --terrain flat --json", ()),
        ("report", "report hexapod --terrain flat -o {out}", ("report.json",)),
        (
            "gait",
            "gait hexapod --terrain flat --gait tripod --instants 4 -o {out}",
            ("gait.json",),
        ),
        (
            "size",
            "size hexapod --terrain flat --material aluminium-6061-t6 --safety 2 -o {out}",
            ("sizing.json",),
        ),
        ("view", "view hexapod --terrain flat -o {out}/scene.html", ("scene.html",)),
        ("envelope", "envelope quadruped --terrain flat --json", ()),
        (
            "wmr forces",
            "wmr forces stair_wmr --stair stairs --state 1 --theta1 0:10:5 --json",
            (),
        ),
        ("wmr climb", "wmr climb stair_wmr --stair stairs --steps 1 --json", ()),
        ("wmr max-step", "wmr max-step stair_wmr --stair stairs --steps 1 --json", ()),
        (
            "wmr optimize",
            "wmr optimize stair_wmr --stair stairs --weights 1 --population 5 --generations 1 "
            "--initial 2 --workers 1 --risers 2 --treads 0.22 --mus 0.6 --flight-steps 1 "
            "-o {out}",
            ("pareto.json",),
        ),
        (
            "wmr robust",
            "wmr robust stair_wmr --risers 2 --treads 0.22 --mus 0.6 --flight-steps 1 --json",
            (),
        ),
        (
            "wmr simulate",
            "wmr simulate stair_wmr --stair stairs --steps 1 --duration 2 --no-animation -o {out}",
            ("simulate.json",),
        ),
        ("leg step", "leg step leg_mechanism --terrain flat --instants 5 --json", ()),
    )
}
NAMES = {"FOOT": "LF", "JOINT": "LF_hip"}
#: Cheaper runs of the same computation (see RUNNERS).
VIEW_GAIT_ARGV = "view hexapod --terrain flat --gait tripod --instants 4 -o {out}/scene.html"
VIEW_GAIT = (VIEW_GAIT_ARGV.split(), ("scene.html",))
#: Where the legal values of a command's option run when the command itself is slow: a cheaper
#: command whose same option feeds the same computation (the refused values run on the command
#: itself). gait and size --gait plan and walk the gait as view --gait does (gait then plots for
#: 3 s a run); max-step repeats climb; optimize reads its stair set as robust does.
GAIT_OPTIONS = ("at", "yaw", "base_height", "step_length", "step_height", "duty", "speed",
                "shift_margin", "tilt")  # fmt: skip
RUNNERS: dict[tuple[str, str], tuple[list[str], tuple[str, ...]]] = {
    **{("gait", dest): VIEW_GAIT for dest in GAIT_OPTIONS},
    **{(command, dest): VIEW_GAIT for command in ("size", "view") for dest in GAIT_OPTIONS[3:]},
    ("wmr max-step", "mu"): COMMANDS["wmr climb"],
    **{("wmr optimize", dest): COMMANDS["wmr robust"] for dest in ("risers", "treads", "mus")},
}
#: The commands that run the legal values of the options the placing commands share (the
#: stance and forces parents: one argparse action each, read by the same functions): place
#: places, solve solves by one method, compare by every method. The other placing commands
#: (stability, overturn, report, size, view) try those options' refused values only.
OWNERS = ("place", "solve", "compare")


def _commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()) -> Iterator:
    """(command path, its parser) for every command that runs (no sub-commands)."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs and path:
        yield " ".join(path), parser
    for action in subs:
        for name, child in action.choices.items():
            yield from _commands(child, (*path, name))


def _valued(parser: argparse.ArgumentParser) -> Iterator[argparse.Action]:
    for action in parser._actions:
        if action.nargs == 0 or isinstance(action, argparse._SubParsersAction):
            continue
        if isinstance(action, argparse._HelpAction | argparse._VersionAction):
            continue
        yield action


def _numeric_options(parser: argparse.ArgumentParser) -> list[tuple[argparse.Action, Numeric]]:
    return [(a, a.type.numeric) for a in _valued(parser) if hasattr(a.type, "numeric")]


def test_every_option_with_a_value_is_numeric_or_listed():
    unbounded, unlisted, bad_example = [], [], []
    for command, parser in _commands(build_parser()):
        for action in _valued(parser):
            numeric = getattr(action.type, "numeric", None)
            name = f"{command} {'/'.join(action.option_strings) or action.dest}"
            if numeric is not None:
                if not all(math.isfinite(b.low) and math.isfinite(b.high) for b in numeric.bounds):
                    unbounded.append(name)
                try:
                    action.type(_text(numeric, numeric.example))
                except argparse.ArgumentTypeError:
                    bad_example.append(name)
            elif action.choices is None and action.dest not in NOT_NUMERIC:
                unlisted.append(f"{name} (type {action.type})")
    assert not unlisted, f"options without a numeric type, not in NOT_NUMERIC: {unlisted}"
    assert not unbounded, f"numeric options with an infinite bound: {unbounded}"
    assert not bad_example, f"numeric options refusing their own example: {bad_example}"


def test_every_command_has_a_cheap_run():
    assert {c for c, p in _commands(build_parser()) if _numeric_options(p)} <= set(COMMANDS)


def test_runners_take_the_same_numbers():
    parsers = dict(_commands(build_parser()))
    for (command, dest), (base, _) in RUNNERS.items():
        runner = parsers[" ".join(base[: 2 if base[0] in ("wmr", "leg") else 1])]
        mine = [set(a.type.numeric.bounds) for a in _valued(parsers[command]) if a.dest == dest]
        theirs = [set(a.type.numeric.bounds) for a in _valued(runner) if a.dest == dest]
        assert mine and mine == theirs, (command, dest)


def _text(numeric: Numeric, values: tuple[str, ...]) -> str:
    text = numeric.template.format(*values)
    for placeholder, name in NAMES.items():
        text = text.replace(placeholder, name)
    return text


def _edges(bound: Bound, integer: bool) -> list[str]:
    """The legal ends of ``bound`` (just inside an open end); none for a count (its largest
    values are long runs by design, tests/test_cli_hardening.py bounds them)."""
    if integer:
        return []
    inside = []
    for end, toward, is_open in (
        (bound.low, bound.high, bound.low_open),
        (bound.high, bound.low, bound.high_open),
    ):
        if not is_open:
            inside.append(repr(end))
        elif end != 0.0:  # next to an open 0, 1e-300 of VALUES is just inside
            inside.append(repr(end + 1e-9 * (toward - end)))
    return inside


def _cases(parser: argparse.ArgumentParser) -> Iterator[tuple[argparse.Action, str]]:
    """(option, value text): every number of every numeric option at every value."""
    seen = set()
    for action, numeric in _numeric_options(parser):
        for k, bound in enumerate(numeric.bounds):
            radians = tuple(f"{v}rad" for v in VALUES) if numeric.angle else ()
            for value in (*VALUES, *radians, *_edges(bound, numeric.integer)):
                values = list(numeric.example)
                values[k] = value
                text = _text(numeric, tuple(values))
                if (action.dest, text) not in seen:
                    seen.add((action.dest, text))
                    yield action, text


def _strict_json(text: str) -> object:
    def refuse(name: str) -> None:
        raise ValueError(f"non-finite JSON number {name}")

    return json.loads(text, parse_constant=refuse)


def _finite_outputs(out: str, folder: Path, files: tuple[str, ...]) -> None:
    """The run's JSON (stdout, or its files; the view's scene inside its page) parses
    strictly: every number is finite."""
    if out.lstrip().startswith(("{", "[")):
        _strict_json(out)
    for name in files:
        text = (folder / name).read_text()
        if name.endswith(".html"):
            scene = re.search(r'id="legforce-scene">(.*?)</script>', text, re.S)
            assert scene is not None
            text = scene.group(1).replace("<\\/", "</")
        _strict_json(text)


def _legal(action: argparse.Action, text: str) -> bool:
    """The option's type takes ``text``."""
    try:
        action.type(text)
    except argparse.ArgumentTypeError:
        return False
    return True


def _problems(
    action: argparse.Action, text: str, code: int, out: str, err: str, check_outputs
) -> str | None:
    """What is wrong with one run (None: nothing)."""
    if code not in (0, 1, 2):
        return f"exit {code}"
    if "Traceback" in err:
        return "a traceback"
    if re.search(r"Warning\)|overflow|invalid value|divide by zero", err):
        return f"a Python warning: {err.strip()[:300]}"
    if code == 2 and len(err.splitlines()) != 1:
        return f"exit 2 with more than one stderr line: {err.strip()[:300]}"
    if not _legal(action, text) and not (
        code == 2 and any(f"argument {o}" in err for o in action.option_strings)
    ):  # a value the type refuses: argparse's one line names the option
        return f"not refused by the option's type: exit {code}, {err.strip()[:300]}"
    if code == 0:
        try:
            check_outputs(out)
        except (ValueError, OSError, AssertionError) as exc:
            return f"exit 0 with a non-finite or missing output ({exc})"
    return None


def _shared(parsers: dict) -> set[int]:
    """The actions of the placing commands' shared parents (ids)."""
    return {id(a) for name in OWNERS for a in parsers[name]._actions}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_number_at_every_value(capsys, tmp_path, command):
    if command == "wmr simulate":
        pytest.importorskip("mujoco")
    parsers = dict(_commands(build_parser()))
    shared = _shared(parsers) if command not in OWNERS else set()
    failures = []
    for k, (action, text) in enumerate(_cases(parsers[command])):
        legal = _legal(action, text)
        if legal and id(action) in shared:
            continue  # run by the owners
        base, files = COMMANDS[command]
        if legal and (command, action.dest) in RUNNERS:
            base, files = RUNNERS[command, action.dest]
        folder = tmp_path / f"run{k}"
        argv = [w.replace("{out}", str(folder)) for w in base]
        with warnings.catch_warnings():
            warnings.simplefilter("always")  # every warning reaches stderr, each time
            code, out, err = run_cli(capsys, *argv, action.option_strings[-1], text)
        problem = _problems(
            action, text, code, out, err, lambda o, f=folder, n=files: _finite_outputs(o, f, n)
        )
        if problem:
            failures.append(f"{action.option_strings[-1]} {text!r}: {problem}")
    assert not failures, "\n".join(failures)
