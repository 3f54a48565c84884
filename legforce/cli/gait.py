"""``gait``: the gait-cycle analysis."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from legforce.cli.common import (
    ANGLE,
    MAX_GAIT_INSTANTS,
    UsageError,
    angle_deg,
    bounded_int,
    finite_float,
    guard_folder,
    load_robot_arg,
    load_terrain_arg,
)
from legforce.cli.numbers import (
    ANGLE_BOUND,
    GAIT_LENGTH,
    GAIT_LENGTH_MAX_M,
    POSITION,
    ROBOT_LENGTH,
    SPEED,
    XY,
    parse_xy,
    usage_error,
)
from legforce.core.progress import cli_progress
from legforce.forces.methods import METHODS

#: Files ``gait`` writes into its folder.
GAIT_FILES = (
    "gait.json",
    "gait.csv",
    "gait_time_series.png",
    "gait_top_view.png",
    "gait_joint_torques.png",
)


def check_gait_budget(args: argparse.Namespace) -> None:
    """Refuse more than :data:`MAX_GAIT_INSTANTS` instants in all, before any work."""
    if args.instants * args.steps > MAX_GAIT_INSTANTS:
        raise UsageError(
            f"--instants {args.instants} x --steps {args.steps} = {args.instants * args.steps} "
            f"instants: at most {MAX_GAIT_INSTANTS} (see the README, Command-line limits)"
        )


def gait_parameters(args: argparse.Namespace):
    """The :class:`~legforce.gait.plan.GaitParameters` of the gait options
    (:func:`add_gait_options`,
    ``--base-height`` and, for ``gait``, ``--at`` and ``--yaw``)."""
    from legforce.gait import GaitParameters

    at = getattr(args, "at", None)
    at_xy = usage_error(parse_xy, "--at", at) if at is not None else (0.0, 0.0)
    return GaitParameters(
        step_length=args.step_length,
        step_height=args.step_height,
        duty=args.duty,
        speed=args.speed,
        body_height=args.base_height,
        instants=args.instants,
        cycles=args.steps,
        body_shift=args.body_shift,
        swing_tilt_rad=None if args.tilt is None else float(np.radians(args.tilt)),
        start_xy_m=(float(at_xy[0]), float(at_xy[1])),
        yaw_rad=float(np.radians(getattr(args, "yaw", 0.0) or 0.0)),
        **({} if args.shift_margin is None else {"shift_margin_m": args.shift_margin}),
    )


def gait_header(args: argparse.Namespace, robot, surface, plan, params) -> dict[str, object]:
    """gait.json's description of the run: terrain, gait, method, parameters (SI: the heading
    in rad, as ``--yaw`` in degrees), the lift-off order and phases, and the command's exit
    rule."""
    import dataclasses

    from legforce.gait import gait_phases

    phases, default_duty = gait_phases(robot, plan.gait)
    parameters = dataclasses.asdict(params)
    parameters["duty"] = params.duty if params.duty is not None else default_duty
    parameters["period_s"] = params.step_length / params.speed
    return {
        "terrain": {"name": surface.name, "source": str(args.terrain)},
        "gait": plan.gait,
        "method": args.method,
        "parameters": parameters,
        "lift_off_order": sorted(phases, key=phases.__getitem__),
        "lift_off_phases": phases,
    }


def walk(args: argparse.Namespace, command: str, robot=None):
    """Load the robot (unless given) and terrain of ``args``, plan its gait and analyse every
    instant (with a progress line for ``command``): ``(robot, surface, plan, params,
    instants)``, for ``gait`` and ``view --gait``."""
    from legforce.gait import analyse_plan, plan_gait

    if robot is None:
        robot = load_robot_arg(args.robot, args.estimate_sections)
    surface = load_terrain_arg(args.terrain)
    params = gait_parameters(args)
    plan = plan_gait(robot, surface, args.gait, params)
    progress = cli_progress(command, "instants")
    instants = analyse_plan(robot, surface, plan, args.method, progress=progress)
    return robot, surface, plan, params, instants


def gait_stances(args: argparse.Namespace, robot, surface) -> tuple[list, dict[str, str]]:
    """Every instant of the gait, placed as ``legforce gait`` places them (the legs start
    from the last placed instant); an instant that cannot be placed is reported."""
    from legforce.core.errors import PlacementError
    from legforce.design.sizing import SizingStance
    from legforce.gait import plan_gait
    from legforce.stance.placement import place_feet

    check_gait_budget(args)
    plan = plan_gait(robot, surface, args.gait, gait_parameters(args))
    stances, failed, angles = [], {}, None
    for k, t in enumerate(plan.times_s):
        label = f"{args.gait} t = {float(t):.6g} s"
        targets = dict(zip(plan.foot_names, plan.targets_world_m[k], strict=True))
        q = robot.configuration(plan.base_world_m[k], plan.base_rotation[k], angles)
        try:
            placement = place_feet(robot, surface, targets, plan.support_names(k), q)
        except PlacementError as exc:
            failed[label] = str(exc)
            continue
        angles = robot.joint_angles(placement.q)
        stances.append(SizingStance(label, placement))
    return stances, failed


def _cmd_gait(args: argparse.Namespace) -> int:
    from legforce.gait import gait_summary
    from legforce.report.gait import write_gait_report

    check_gait_budget(args)
    guard_folder(args.output, GAIT_FILES, args.robot, args.terrain)
    robot, surface, plan, params, instants = walk(args, "legforce gait")
    title = f"{robot.name} on {surface.name}: {args.gait} gait, {args.method} method"
    header = gait_header(args, robot, surface, plan, params)
    modes_line = ""
    if args.modes:
        from legforce.gait.modes import gait_modes, modes_text

        header["failure_modes"] = gait_modes(instants)
        modes_line = f"; {modes_text(header['failure_modes'])}"  # type: ignore[arg-type]
    written = write_gait_report(instants, Path(args.output), robot, title=title, header=header)
    summary = gait_summary(instants)
    sys.stdout.write(
        f"{summary['instants']} instants, {summary['flagged']} flagged, {summary['failed']} "
        f"failed; {_worst_text(instants)}{modes_line}; wrote {len(written)} files to "
        f"{args.output}\n"
    )
    first = summary["first_failure"]
    if first is None:
        return 0
    reason = first["reason"]  # type: ignore[index]
    reason = reason if len(reason) <= 160 else reason[:157] + "..."
    every = summary["failed"] == summary["instants"]
    sys.stderr.write(
        f"legforce gait: {'every instant' if every else str(summary['failed']) + ' instants'} "
        f"failed (first at t = {first['time']:.4g} s: {reason}); see gait.json\n"  # type: ignore[index]
    )
    return 1 if every else 0


def _worst_text(instants) -> str:
    """The summary's worst utilisation over the gait, its segment and time."""
    from legforce.gait import worst_instant

    worst = worst_instant(instants)
    if worst is None and all(i.failure for i in instants):
        return "worst utilisation: none (no instant analysed)"
    if worst is None:
        return "worst utilisation: none (no leg segment has a section and material)"
    return (
        f"worst utilisation {worst.utilisation:.4g} ({worst.critical_segment} at "
        f"t = {worst.time:.4g} s)"
    )


def add_parsers(sub) -> None:
    """The ``gait`` sub-parser."""
    p = sub.add_parser(
        "gait",
        help="gait-cycle analysis: forces, margins, torques over time",
        description="Walk the robot over the terrain in a gait: at each instant place the "
        "stance, distribute the forces, and compute the stability margin and joint torques; "
        "write gait.json, gait.csv and plots into the -o folder.",
    )
    p.add_argument("robot", help="shipped robot name or robot YAML path")
    p.add_argument("--terrain", required=True, help="shipped terrain name or terrain YAML path")
    p.add_argument(
        "--gait",
        required=True,
        help="tripod (an even number of legs, 6 or more), wave (4 legs or more; on 4 legs with "
        "the body shift: the waved gait) or swinging (4 legs; tilts the platform and its load); "
        "the lift-off order comes from the feet's positions or the robot's gait_order",
    )
    add_gait_options(p)
    p.add_argument(
        "--base-height",
        type=ROBOT_LENGTH,
        help=f"body height above the footholds [m], {ROBOT_LENGTH.numeric.bounds[0]} "
        "(default: the nominal stance's)",
    )
    p.add_argument(
        "--at",
        type=XY,
        metavar="X,Y",
        help=f"where the nominal feet's centroid stands at t = 0 [m], each {POSITION} "
        "(default 0,0)",
    )
    p.add_argument(
        "--yaw",
        type=ANGLE,
        default=0.0,
        help=f"heading of the base and the walk [deg; or 0.5rad], {ANGLE_BOUND} (default 0)",
    )
    p.add_argument("--method", choices=list(METHODS), default="flexibility", help="force method")
    p.add_argument(
        "--estimate-sections",
        metavar="MATERIAL",
        help="estimate each leg segment of a URDF robot as a round tube of this shipped "
        "material (as solve's option; default: the sidecar's sections)",
    )
    p.add_argument(
        "--modes",
        action="store_true",
        help="also every failure mode at every instant (the leg frame's buckling factor, the "
        "governing segment and mode) into gait.json's failure_modes; one buckling analysis per "
        "instant, 10-30 ms each",
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="folder for gait.json, .csv and plots (exit 0, failed instants listed in them and "
        "counted; exit 1 when every instant failed)",
    )
    p.set_defaults(func=_cmd_gait)


def add_gait_options(p: argparse.ArgumentParser) -> None:
    """The gait's options other than ``--gait``, ``--base-height`` and ``--method`` (shared
    with ``size --gait``)."""
    p.add_argument(
        "--steps",
        type=bounded_int(1, MAX_GAIT_INSTANTS // 4),
        default=1,
        help=f"gait cycles (default 1; instants x steps <= {MAX_GAIT_INSTANTS})",
    )
    p.add_argument(
        "--instants",
        type=bounded_int(4, MAX_GAIT_INSTANTS),
        default=48,
        help=f"instants per cycle (default 48; instants x steps <= {MAX_GAIT_INSTANTS})",
    )
    length = GAIT_LENGTH.numeric.bounds[0]
    p.add_argument(
        "--step-length", type=GAIT_LENGTH, default=0.10, help=f"stride [m], {length} (default 0.10)"
    )
    p.add_argument(
        "--step-height", type=GAIT_LENGTH, default=0.04, help=f"swing height [m], {length}"
    )
    p.add_argument(
        "--duty",
        type=finite_float(0.5, 1.0, low_inclusive=True),
        help="duty factor, in [0.5, 1) (default: the gait's)",
    )
    p.add_argument(
        "--speed",
        type=SPEED,
        default=0.05,
        help=f"body speed [m/s], {SPEED.numeric.bounds[0]} (default 0.05)",
    )
    p.add_argument(
        "--body-shift",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="shift the body away from each leg before it lifts (the waved gait; default: on "
        "for the quadruped wave gait, off otherwise)",
    )
    p.add_argument(
        "--shift-margin",
        type=finite_float(0.0, GAIT_LENGTH_MAX_M, low_inclusive=True, high_inclusive=True),
        help="distance of the centre of mass inside the support polygon that the body shift or "
        f"the swinging tilt aims at [m], in [0, {GAIT_LENGTH_MAX_M:g}] (default 0.02, "
        "legforce's choice)",
    )
    p.add_argument(
        "--tilt",
        type=angle_deg(0.0, 90.0, low_inclusive=True),
        help="platform tilt of the swinging gait [deg; or 0.05rad] (default: the smallest that "
        "reaches the shift margin)",
    )
