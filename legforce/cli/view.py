"""``view``: the interactive 3-D scene of a stance or a gait, one self-contained HTML file."""

from __future__ import annotations

import argparse
import sys

from legforce.cli.common import (
    UsageError,
    forces_parent,
    guard_output,
    load_robot_arg,
    solve_options,
    stance_from_args,
    stance_parent,
)
from legforce.forces.methods import METHODS

#: gaits ``view --gait`` plays (those of ``legforce gait``)
GAITS = ("tripod", "wave", "swinging")
#: stance options that place one stance: the gait places every instant itself
_STANCE_ONLY = ("support", "keep_joints", "joints")


def _given(args: argparse.Namespace, parent: argparse.ArgumentParser, names) -> list[str]:
    """The options among ``names`` (dests of ``parent``) that differ from their defaults."""
    defaults = {a.dest: a.default for a in parent._actions}
    options = {a.dest: a.option_strings[0] for a in parent._actions if a.option_strings}
    return [options[n] for n in names if n in defaults and getattr(args, n, None) != defaults[n]]


def _check_gait_options(args: argparse.Namespace) -> None:
    """Refuse, before any work, options that ``--gait`` would ignore."""
    forces = forces_parent()
    ignored = _given(args, stance_parent(), _STANCE_ONLY) + _given(
        args, forces, [a.dest for a in forces._actions if a.dest not in ("estimate_sections",)]
    )
    if ignored:
        raise UsageError(
            f"{', '.join(ignored)}: not used with --gait (each instant is placed and solved as "
            "`legforce gait` does); leave them out, or drop --gait to view one stance"
        )


def _check_output_name(path: str) -> None:
    if not path.lower().endswith((".html", ".htm")):
        raise UsageError(f"-o {path}: expected an .html file name (the scene is one HTML page)")


def _stance_frames(args: argparse.Namespace, robot):
    from legforce.forces import solve
    from legforce.report.notes import force_notes
    from legforce.view import frame_input_of_solution

    placement = stance_from_args(args, robot)
    solution = solve(placement, args.method, **solve_options(args, qp=args.method == "qp"))  # type: ignore[arg-type]
    title = f"{placement.robot.name} on {placement.surface.name}"
    frame = frame_input_of_solution(placement, solution, notes=force_notes(solution))
    return placement.robot, placement.surface, [frame], title


def _gait_frames(args: argparse.Namespace, robot):
    from legforce.cli.gait import walk
    from legforce.core.errors import LegforceError
    from legforce.view import frame_input_of_instant

    robot, surface, _, _, instants = walk(args, "legforce view", robot)
    frames = [frame_input_of_instant(i, args.method) for i in instants]
    if all(f.placement is None for f in frames):
        raise LegforceError(f"no instant of the gait could be placed: {instants[0].failure}")
    return robot, surface, frames, f"{robot.name} on {surface.name}: {args.gait} gait"


def _cmd_view(args: argparse.Namespace) -> int:
    from legforce.view import build_scene, write_scene_html

    _check_output_name(args.output)
    guard_output(args.output, args.robot, args.terrain)
    if args.gait:
        from legforce.cli.gait import check_gait_budget

        _check_gait_options(args)
        check_gait_budget(args)
    robot = load_robot_arg(args.robot, args.estimate_sections)
    if args.meshes:  # the meshes the page draws, noted before the work (an output among them)
        from legforce.view.meshes import note_visual_meshes

        note_visual_meshes(robot)
    if args.gait:
        robot, surface, frames, title = _gait_frames(args, robot)
    else:
        robot, surface, frames, title = _stance_frames(args, robot)
    scene = build_scene(robot, surface, frames, title, meshes=args.meshes)
    write_scene_html(scene, args.output)
    failed = sum(1 for f in frames if f.failure)
    what = f"{len(frames)} instants ({failed} not analysed)" if args.gait else "1 stance"
    sys.stdout.write(f"wrote {args.output}: {what}, open it in a browser (works offline)\n")
    return 0


def add_parsers(sub, stance: argparse.ArgumentParser, forces: argparse.ArgumentParser) -> None:
    """The ``view`` sub-parser."""
    from legforce.cli.gait import add_gait_options

    p = sub.add_parser(
        "view",
        parents=[stance, forces],
        help="interactive 3-D scene of a stance or a gait (one offline HTML file)",
        description="Place the stance and solve its forces (or, with --gait, walk the gait), "
        "then write one self-contained HTML page (three.js inline, opens offline) showing the "
        "robot, the terrain, the contact frames, the foot forces as arrows with a scale bar, "
        "the friction cones, the support polygon and the centre of mass's projection; with "
        "--gait a time slider plays the instants.",
    )
    p.add_argument("--method", choices=list(METHODS), default="flexibility", help="force method")
    p.add_argument(
        "--gait",
        choices=GAITS,
        help="walk this gait (as `legforce gait`) and add a time slider (default: one stance)",
    )
    add_gait_options(p)
    p.add_argument(
        "--meshes",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="draw a URDF robot's visual meshes (default); --no-meshes: capsules along the "
        "segments (reading a robot's meshes takes seconds)",
    )
    p.add_argument("-o", "--output", required=True, help="the HTML file to write (scene.html)")
    p.set_defaults(func=_cmd_view)
