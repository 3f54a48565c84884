"""What every command shares: the argument parser class, argument readers, loading the robot
and terrain arguments, the guard against overwriting inputs, and atomic output."""

from __future__ import annotations

import argparse
import dataclasses
import fnmatch
import logging
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from legforce.cli.numbers import (  # noqa: F401 (the argparse types, for the commands)
    ANGLE,
    ANGLE_BOUND,
    FOOTHOLD,
    FOOTHOLD_ERROR,
    FORCE,
    JOINTS,
    LOAD,
    POSITION,
    ROBOT_LENGTH,
    STIFFNESS,
    TERRAIN_STIFFNESS,
    XY,
    angle_deg,
    bounded_int,
    finite_float,
    parse_foothold_error,
    parse_joints,
    parse_stiffness,
    parse_xy,
    to_degrees,
    usage_error,
)
from legforce.core.constants import FOOTHOLD_SEARCH_M, FOOTHOLD_SLOPE_MAX_DEG
from legforce.core.errors import InputError, LegforceError

log = logging.getLogger("legforce")

CONES = ("inner", "outer", "exact")
OBJECTIVES = ("min-force", "min-friction", "closest")
#: the QP back end by default: legforce.forces.qp.DEFAULT_SOLVER (not imported: the CLI loads
#: the force modules only when a command needs them; tests/test_cli.py keeps them equal)
DEFAULT_SOLVER = "daqp"

# -- count bounds, checked before any work starts (listed in the README, "Command-line limits")
#: Facets of the friction pyramid. At 1024 the inner pyramid's cone scale cos(pi/k) is within
#: 5e-6 of the exact cone (use ``--cone exact`` for more). The hexapod's QP on slope-10deg took
#: 0.07 s with 1024 facets and 8.2 s with 100000.
MAX_FACETS = 1024
#: Gait instants in all (``--instants`` x ``--steps``): 20000 hexapod tripod instants on flat
#: ground took 21 s and 570 MB; a quadruped on wavy ground costs about 12 ms an instant (4 min).
MAX_GAIT_INSTANTS = 20000
#: Samples of ``wmr forces --theta1``: 10001 samples of state 1 took 39 s (3.7 ms each).
MAX_THETA_SAMPLES = 10001
#: Worker processes of ``wmr optimize``: each imports its own Python, NumPy and legforce (170 MB,
#: 2.4 s), so 64 take about 11 GB; more processes than cores only add start-up time and memory.
MAX_WORKERS = 64
#: Designs ``wmr optimize`` evaluates in all (``--initial`` + 1 + weights x population x
#: (generations + 1)): one climb takes 0.3 s, so 100000 designs are about 8 h on one core and
#: 4 h on two (781 designs took 253 s on the 2-core machine).
MAX_EVALUATIONS = 100000
#: Weight vectors (DE runs) of ``wmr optimize``: choosing 1000 of them takes 0.24 s.
MAX_WEIGHTS = 1000


class DefaultsFormatter(argparse.HelpFormatter):
    """Help that shows every option's default, unless its text already names it."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if (
            action.option_strings
            and "default" not in text
            and not any(default is v for v in (None, False, argparse.SUPPRESS))
            and action.nargs != 0
        ):
            text += " (default: %(default)s)"
        return text


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors, exit code 2 and every default in the help."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        hint = _suggestion(self, message)
        self.exit(2, f"{self.prog}: error: {message}{hint} (see {self.prog} --help)\n")


#: argparse's "invalid choice" message (Python 3.10-3.13 spellings: choices quoted or not)
_INVALID_CHOICE = re.compile(r"invalid choice: '(?P<word>[^']*)' \(choose from (?P<choices>.*)\)$")
_UNRECOGNIZED = re.compile(r"unrecognized arguments: (?P<words>.*)$")


def _suggestion(parser: argparse.ArgumentParser, message: str) -> str:
    """A "did you mean" for argparse's invalid choice or unknown option, else ``""``."""
    from legforce.core.text import did_you_mean

    choice = _INVALID_CHOICE.search(message)
    if choice:
        choices = [c.strip().strip("'") for c in choice["choices"].split(",")]
        return did_you_mean(choice["word"], choices)
    unknown = _UNRECOGNIZED.search(message)
    if unknown:
        options = [w for w in unknown["words"].split() if w.startswith("--")]
        if options:
            valued, flags = _option_kinds(parser)
            return did_you_mean(options[0].split("=")[0], sorted(valued | flags))
    return ""


class UsageError(InputError):
    pass


# -- the command line before argparse ------------------------------------------------------------
def _option_kinds(parser: argparse.ArgumentParser) -> tuple[set[str], set[str]]:
    """Option strings taking a value, and those taking none, over the whole parser tree."""
    valued: set[str] = set()
    flags: set[str] = set()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                v, f = _option_kinds(child)
                valued |= v
                flags |= f
        elif action.option_strings:
            (flags if action.nargs == 0 else valued).update(action.option_strings)
    return valued, flags


def _takes_value(word: str, valued: set[str], flags: set[str]) -> bool:
    """``word`` is an option taking a value, or an abbreviation (``--terrain-stiff``) of such
    options only (argparse resolves it)."""
    if word in valued:
        return True
    if not word.startswith("--") or "=" in word or word in flags:
        return False
    return any(v.startswith(word) for v in valued) and not any(f.startswith(word) for f in flags)


def join_option_values(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """``--at -0.1,0.2`` -> ``--at=-0.1,0.2``: a value starting with '-' after an option that
    takes one.

    argparse reads any word starting with '-' (other than a plain negative number) as an
    option, so ``--at -0.1,0.2``, ``--load -5,0,0@0,0,0`` or ``--theta1 -30:0:1`` would fail
    with "expected one argument". The next word is joined to the option when it starts with a
    single '-', is not '-' alone (stdin/stdout) and is not itself an option (an abbreviated
    option name counts when every option it abbreviates takes a value). Empty values
    (``--at ''``, ``--support=``) are refused here, naming the option. Words after ``--`` are
    left alone.
    """
    valued, flags = _option_kinds(parser)
    valued -= flags  # never the case today; a name that is both is left to argparse
    out: list[str] = []
    words = list(argv)
    k = 0
    while k < len(words):
        word = words[k]
        if word == "--":
            out.extend(words[k:])
            break
        name, equals, value = word.partition("=")
        if word.startswith("--") and equals and name in valued and not value:
            parser.error(f"argument {name}: expected a value, got an empty string")
        if _takes_value(word, valued, flags) and k + 1 < len(words):
            following = words[k + 1]
            if following == "":
                parser.error(f"argument {word}: expected a value, got an empty string")
            if (
                following.startswith("-")
                and not following.startswith("--")
                and following != "-"
                and following not in valued | flags
            ):
                out.append(f"{word}={following}")
                k += 2
                continue
        out.append(word)
        k += 1
    return out


# -- argument helpers ----------------------------------------------------------------------------
def _read_stdin() -> str:
    """The description on stdin, read no further than one character past the size limit (the
    limit's check then refuses it without the rest ever being held in memory)."""
    from legforce.core.limits import DESCRIPTION_MAX_BYTES

    return sys.stdin.read(DESCRIPTION_MAX_BYTES + 1)


def load_robot_arg(arg: str, estimate_sections: str | None = None):
    """The robot ``arg`` names (``-``: stdin); ``estimate_sections``: a material whose tubes
    estimate a URDF robot's leg sections (``--estimate-sections``)."""
    from legforce.core.description import load_yaml_text
    from legforce.robot.load import load_robot, robot_from_dict

    if arg == "-":
        data = load_yaml_text(_read_stdin(), "<stdin>")
        return robot_from_dict(data, "<stdin>", Path.cwd(), estimate_sections)
    return load_robot(arg, estimate_sections)


def load_terrain_arg(arg: str):
    from legforce.core.description import load_yaml_text
    from legforce.terrain.load import load_terrain, terrain_from_dict

    if arg == "-":
        return terrain_from_dict(load_yaml_text(_read_stdin(), "<stdin>"), "<stdin>", Path.cwd())
    return load_terrain(arg)


def _check_writable_folder(folder: Path, option: str, shown: str) -> None:
    """Refuse a folder that cannot be created or written: a regular file on its path, or no
    write permission on the nearest existing folder."""
    probe = folder
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise UsageError(f"{option} {shown}: {probe} is a file, not a folder")
    if probe.is_dir() and not os.access(probe, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {shown}: no permission to write in {probe}")


def input_file(item: str | None) -> Path | None:
    """The file an input argument reads: a path as given, or a shipped robot or terrain name
    resolved to its file (``stair_wmr`` -> ``.../robots/stair_wmr.yaml``); None for stdin."""
    if not item or item == "-":
        return None
    if Path(item).is_file():
        return Path(os.path.realpath(item))
    from legforce.core.library import resolve

    for kind in ("robots", "terrain"):
        try:
            return Path(os.path.realpath(resolve(item, kind)))
        except (LegforceError, OSError):
            continue
    return None


def _output_path(path: str | Path, option: str, shown: str | None = None) -> Path:
    """The file or folder an output ``path`` writes, symbolic links followed (an output is
    written through a link, :mod:`legforce.core.io`); a link to nowhere or a loop is refused."""
    from legforce.core.io import OutputError, output_target

    try:
        return output_target(path)
    except OutputError as exc:
        where = f"{path} is " if shown is not None else ""
        raise UsageError(f"{option} {shown or path}: {where}{exc.reason}") from None


def guard_output(path: str | None, *inputs: str | None, option: str = "-o") -> None:
    """Refuse, before any work, an output file that is an input (given by path or by shipped
    name; a symbolic or hard link to one counts), a folder, a link to nowhere or a loop, or not
    writable; then declare it to the run (:func:`legforce.core.reads.plan_output`), which refuses
    it the moment a loader reads it (a URDF, a mesh, a grid a description names)."""
    if path is None or path == "-":
        return
    from legforce.core.reads import plan_output, same_file

    target = _output_path(path, option)
    for item in inputs:
        source = input_file(item)
        if source is not None and same_file(source, target):
            raise UsageError(f"{option} {path}: refusing to overwrite the input file {item}")
    if target.is_dir():
        raise UsageError(f"{option} {path}: is a folder, expected a file name")
    _check_writable_folder(target.parent, option, path)
    plan_output(option, path, target)


def _written_entries(folder: Path, names: Sequence[str]) -> list[Path]:
    """The existing entries of ``folder`` (links included) a folder output writing ``names``
    (``*`` patterns allowed) would replace."""
    if not folder.is_dir():
        return []
    return [
        p
        for p in sorted(folder.iterdir())
        if any(fnmatch.fnmatch(p.name, n) for n in names) and os.path.lexists(p)
    ]


def guard_folder(
    folder: str, names: Sequence[str], *inputs: str | None, option: str = "-o"
) -> None:
    """Refuse, before any work, an output folder that would overwrite an input file (any file
    the command writes, ``names``, may be a ``*`` pattern; a link there to an input counts),
    holds a link to nowhere under such a name, or cannot be written; then declare it to the
    run (:func:`legforce.core.reads.plan_output`), which refuses it the moment a loader reads a file
    it would replace."""
    from legforce.core.reads import folder_targets, plan_output, same_file

    target = _output_path(folder, option)
    if target.exists() and not target.is_dir():
        raise UsageError(f"{option} {folder}: exists and is not a folder")
    for entry in _written_entries(target, names):
        _output_path(entry, option, shown=folder)
    written = folder_targets(target, names)
    for item in inputs:
        path = input_file(item)
        if path is None:
            continue
        named = path.parent == target and any(fnmatch.fnmatch(path.name, n) for n in names)
        if named or any(same_file(path, t) for t in written):
            raise UsageError(
                f"{option} {folder}: would overwrite the input file {item} "
                f"(the command writes {', '.join(names)})"
            )
    _check_writable_folder(target, option, folder)
    plan_output(option, folder, target, names)


def emit(text: str, output: str | None) -> None:
    """``text`` on stdout (``output`` ``None`` or ``-``), else written atomically to ``output``
    and ``wrote OUTPUT`` on stdout (every ``-o`` says what it wrote)."""
    from legforce.core.io import write_atomic

    if output is None or output == "-":
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        sys.stdout.write(f"wrote {output}\n")


def stance_from_args(args: argparse.Namespace, robot=None, surface=None):
    """The placement the stance options of ``args`` ask for (``robot`` and ``surface``:
    already loaded, else from ``args.robot`` and ``args.terrain``)."""
    from legforce.stance.placement import place

    if robot is None:
        robot = load_robot_arg(args.robot, getattr(args, "estimate_sections", None))
    surface = surface if surface is not None else load_terrain_arg(args.terrain)
    support = names_list(args.support, "--support") if args.support is not None else None
    at_xy = usage_error(parse_xy, "--at", args.at) if args.at is not None else (0.0, 0.0)
    return place(
        robot,
        surface,
        support=support,
        at_xy=(at_xy[0], at_xy[1]),
        yaw_rad=float(np.radians(args.yaw)),
        base_height_m=args.base_height,
        keep_joints=args.keep_joints,
        joint_angles=joint_angles(args.joints, robot) if args.joints is not None else None,
        footholds=getattr(args, "footholds", "best"),
    )


def names_list(text: str, what: str) -> list[str]:
    """``LF,RF,LH`` -> names; an empty list or an empty item is refused."""
    names = [s.strip() for s in text.split(",")]
    if not all(names):
        raise UsageError(f"{what}: expected comma-separated names (e.g. LF,RF,LH), got {text!r}")
    return names


def joint_angles(text: str, robot) -> dict[str, float]:
    """``NAME=ANGLE,...`` (degrees, or with a unit: ``0.6rad``) -> joint name -> angle [rad]
    (names checked against the robot)."""
    out = {}
    for name, degrees in usage_error(parse_joints, "--joints", text):
        robot.joint_q_index(name)
        out[name] = float(np.radians(degrees))
    return out


def solve_options(args: argparse.Namespace, qp: bool = True) -> dict[str, object]:
    """The solve's keyword options from the shared forces options; ``qp=False`` (a command
    that solves by one method, not the QP) leaves the QP's out (and its module unloaded)."""
    from legforce.beams.structure import TerrainCompliance
    from legforce.forces import parse_load

    options: dict[str, object] = {"limit_torques": args.torque_limits}
    if qp:
        from legforce.forces.qp import QpOptions

        options["qp"] = QpOptions(
            solver=args.solver, cone=args.cone, facets=args.facets, objective=args.objective
        )
    if args.load_module is not None and args.load is None:
        raise UsageError("--load-module: give the load with --load FX,FY,FZ@X,Y,Z")
    if args.load is not None:
        options["load"] = dataclasses.replace(parse_load(args.load), module=args.load_module)
    if args.foothold_error:
        options["foothold_errors"] = _foothold_errors(args.foothold_error)
    if args.terrain_stiffness is not None:
        k_n, k_t = usage_error(parse_stiffness, "--terrain-stiffness", args.terrain_stiffness)
        try:
            options["terrain_compliance"] = TerrainCompliance(k_n=k_n, k_t=k_t)
        except InputError as e:  # the library's rule, named after the option
            raise UsageError(f"--terrain-stiffness: {e}") from e
    return options


def _foothold_errors(values: list[str]) -> dict[str, tuple[float, ...]]:
    """``--foothold-error FOOT=T1,T2,N`` (repeatable) as foot -> (3,) [m]."""
    errors: dict[str, tuple[float, ...]] = {}
    for value in values:
        foot, numbers = usage_error(parse_foothold_error, "--foothold-error", value)
        if foot in errors:
            raise UsageError(f"--foothold-error: foot {foot} given twice")
        errors[foot] = numbers
    return errors


def add_json_output(parser: argparse.ArgumentParser, what: str = "JSON") -> None:
    """``--json`` (the ``what`` on stdout) and ``-o FILE`` (written atomically)."""
    parser.add_argument("--json", action="store_true", help=f"{what} on stdout")
    parser.add_argument(
        "-o", "--output", help=f"write the {what} to this file (atomically; default: stdout)"
    )


def add_load_option(parser: argparse.ArgumentParser) -> None:
    """``--load FX,FY,FZ@X,Y,Z``: an external force at a point."""
    parser.add_argument(
        "--load",
        type=LOAD,
        metavar="FX,FY,FZ@X,Y,Z",
        help=f"external force [N], each component {FORCE}, at a point [m], each coordinate "
        f"{POSITION} (default: none)",
    )


def stance_parent() -> argparse.ArgumentParser:
    """Arguments of every command that places a stance."""
    stance = Parser(add_help=False)
    stance.add_argument("robot", help="shipped robot name or robot YAML path ('-' reads stdin)")
    stance.add_argument(
        "--terrain", required=True, help="shipped terrain name or terrain YAML path"
    )
    stance.add_argument(
        "--support", help="comma-separated support feet (default: all), e.g. LF,RF,LH"
    )
    stance.add_argument(
        "--at",
        type=XY,
        metavar="X,Y",
        help=f"where the support-feet centroid stands [m], each {POSITION} (default 0,0)",
    )
    stance.add_argument(
        "--yaw",
        type=ANGLE,
        default=0.0,
        help=f"heading of the base [deg; or 0.5rad], {ANGLE_BOUND} (default 0)",
    )
    stance.add_argument(
        "--base-height",
        type=ROBOT_LENGTH,
        help=f"base height above the mean foothold [m], {ROBOT_LENGTH.numeric.bounds[0]} "
        "(default: the robot's nominal stance)",
    )
    stance.add_argument(
        "--keep-joints", action="store_true", help="keep joint angles, solve base pose"
    )
    stance.add_argument(
        "--footholds",
        choices=["best", "nominal"],
        default="best",
        help="best: a support foot whose nominal foothold is an edge or a steep face (ground "
        f"tilted over {FOOTHOLD_SLOPE_MAX_DEG:g} deg) moves to the nearest acceptable one within "
        f"{100 * FOOTHOLD_SEARCH_M:g} cm, with a warning where there is none; nominal: every "
        "foot where its nominal point falls",
    )
    stance.add_argument(
        "--joints",
        type=JOINTS,
        metavar="NAME=DEG,...",
        help=f"joint angles overriding the stance [deg; or 0.6rad], each {ANGLE_BOUND} "
        "(default: the nominal stance's)",
    )
    return stance


def forces_parent() -> argparse.ArgumentParser:
    """Arguments of every command that distributes forces."""
    forces = Parser(add_help=False)
    forces.add_argument(
        "--solver",
        default=DEFAULT_SOLVER,
        help="QP backend (default daqp: dense active-set, exact on these small problems; any "
        "installed qpsolvers backend by name, e.g. osqp)",
    )
    forces.add_argument(
        "--cone",
        choices=list(CONES),
        default="inner",
        help="friction cone of the QP: inner (conservative) or outer pyramid, or exact",
    )
    forces.add_argument(
        "--facets",
        type=bounded_int(3, MAX_FACETS),
        default=8,
        help=f"facets of the friction pyramid, 3..{MAX_FACETS}",
    )
    forces.add_argument(
        "--objective",
        choices=list(OBJECTIVES),
        default="min-force",
        help="QP objective",
    )
    add_load_option(forces)
    forces.add_argument(
        "--load-module",
        metavar="MODULE",
        help="module of a modular robot that carries the --load (default: the nearest platform)",
    )
    forces.add_argument(
        "--torque-limits", action="store_true", help="QP respects joint effort limits"
    )
    forces.add_argument(
        "--terrain-stiffness",
        type=TERRAIN_STIFFNESS,
        metavar="KN,KT",
        help=f"terrain springs at every contact, normal and tangential, each {STIFFNESS} "
        "(default: rigid)",
    )
    forces.add_argument(
        "--foothold-error",
        type=FOOTHOLD,
        metavar="FOOT=T1,T2,N",
        action="append",
        default=[],
        help=f"displacement of a foot's foothold in its contact frame, each {FOOTHOLD_ERROR} "
        "(repeatable; "
        "LF=0,0,-0.002: LF stands 2 mm low); the elastic methods only",
    )
    forces.add_argument(
        "--estimate-sections",
        metavar="MATERIAL",
        help="estimate each leg segment of a URDF robot as a round tube of this shipped "
        "material from its link's mass and inertia, replacing the sidecar's sections if any "
        "(README, 'Estimated sections'; default: the sidecar's sections)",
    )
    return forces
