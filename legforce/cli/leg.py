"""``leg step|sole-design|cam``: the planar leg mechanism of seed 001 sect. 8 (kind leg_mechanism).

``leg cam`` (the gravity-compensation cam, seed-math 2.8) is in :mod:`legforce.cli.leg_cam`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from legforce.cli.common import (
    Parser,
    bounded_int,
    emit,
    guard_folder,
    load_terrain_arg,
)
from legforce.cli.leg_cam import add_cam_parser
from legforce.cli.numbers import SPEED

#: Files ``leg step -o DIR`` writes.
STEP_FILES = ("step.json", "step.csv", "step.png")
#: Files ``leg sole-design -o DIR`` writes.
SOLE_FILES = ("sole_design.json", "sole_ranking.csv", "sole_margins.png")
#: Largest ``--instants``: 100000 instants of the shipped leg on flat ground took 36 s and
#: 1.6 GB (``leg step --json``; 10000: 7 s, 360 MB).
MAX_LEG_INSTANTS = 100000
#: Columns of the ``leg step`` table (a subset of the rows; the CSV and JSON have all).
#: (the driven joints' moments M01, M12, M23 follow).
_TABLE = ("t", "phi1", "phi2", "phi3", "lambda", "P_x", "N", "T", "slip_margin")


def _step_result(args: argparse.Namespace):
    from legforce.leg.ground import ground_of_terrain
    from legforce.leg.model import load_leg
    from legforce.leg.step import analyse_step

    leg = load_leg(args.robot)
    ground = ground_of_terrain(load_terrain_arg(args.terrain))
    return analyse_step(leg, ground, instants=args.instants, speed=args.speed)


def _csv(rows: list[dict[str, float]], units: dict[str, str]) -> str:
    from legforce.core.text import csv_text

    keys = list(rows[0])
    return csv_text(
        [[f"{k} [{units[k]}]" for k in keys]] + [[f"{r[k]:.10g}" for k in keys] for r in rows]
    )


def _cmd_leg_step(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json, write_atomic
    from legforce.leg.kinetostatics import DRIVE_NAMES
    from legforce.leg.step import ROW_UNITS

    if args.output:
        guard_folder(args.output, STEP_FILES, args.robot, args.terrain)
    result = _step_result(args)
    s = result.summary()
    if args.output:
        from legforce.leg.plots import plot_step

        folder = Path(args.output)
        folder.mkdir(parents=True, exist_ok=True)
        write_atomic(folder / "step.json", to_json(result.to_json()))
        write_atomic(folder / "step.csv", _csv(result.rows(), ROW_UNITS))
        plot_step(result, folder / "step.png")
    if args.json:
        emit(to_json(result.to_json()), None)
        return 0
    rows = result.rows()
    every = max(1, len(rows) // 20)
    leg = result.leg
    drives = [DRIVE_NAMES[j] for j in leg.drive_joints]
    columns = (*_TABLE, *drives)
    hip = (
        f"hip load {leg.hip_load_N:.4g} N down on A (R01_y = {-leg.hip_load_N:.4g} N, R01_x "
        "unknown)"
        if leg.hip_load_N is not None
        else "no hip load (R01 wholly unknown)"
    )
    lines = [
        f"leg {leg.name} on {result.ground.name}: {len(rows)} instants over "
        f"{leg.duration:.4g} s, mu {leg.mu:g}, drives "
        + ", ".join(f"{d} at {j}" for d, j in zip(drives, leg.drive_joints, strict=True))
        + f"; {hip}",
        " ".join(f"{f'{k} [{ROW_UNITS[k]}]':>15}" for k in columns),
    ]
    for row in rows[::every] + ([rows[-1]] if (len(rows) - 1) % every else []):
        lines.append(" ".join(f"{row[k]:>15.5g}" for k in columns))
    lines.append(
        "largest drive moments: "
        + ", ".join(f"|{d}| {v:.4g} N m" for d, v in s["max_abs_drive_Nm"].items())
        + f"; largest |R01_x| {s['max_abs_R01_x_N']:.4g} N"
    )
    lines.append(
        f"smallest slip margin {s['min_slip_margin_N']:.4g} N at t = "
        f"{s['min_slip_margin_t_s']:.4g} s; smallest N {s['min_N_N']:.4g} N; smallest tipping "
        f"margin {1e3 * s['min_tipping_margin_m']:.4g} mm; slips: {'yes' if s['slips'] else 'no'}"
        f", lifts off: {'yes' if s['lifts_off'] else 'no'}, tips: {'yes' if s['tips'] else 'no'}"
    )
    lines.append(
        f"residuals: closure {s['closure_residual_max_m']:.2g} m, equilibrium "
        f"{s['equilibrium_residual_max_rel']:.2g} (relative), power balance "
        f"{s['power_residual_max_rel']:.2g} (relative)"
    )
    sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _cmd_leg_sole_design(args: argparse.Namespace) -> int:
    from legforce.leg.design import TOLERANCE_M, design_sole, write_design
    from legforce.leg.model import load_leg

    guard_folder(args.output, SOLE_FILES, args.robot)
    leg = load_leg(args.robot)
    result = design_sole(leg)
    write_design(result, Path(args.output))
    best = result.ranking[0]
    sys.stdout.write(result.table() + "\n")
    sys.stdout.write(
        f"chosen sole: {best.label}, smallest slip margin {best.min_slip_margin:.4g} N over "
        f"{', '.join(result.terrains)} (hip load "
        + ("none" if leg.hip_load_N is None else f"{leg.hip_load_N:.4g} N")
        + f", drives at {', '.join(leg.drive_joints)}); wrote {', '.join(SOLE_FILES)} to "
        f"{args.output}\n"
    )
    near = result.neighbourhood_min_slip_margin
    sys.stdout.write(
        f"within +-{1e3 * TOLERANCE_M:g} mm of every sole parameter ({len(result.neighbours)} "
        "soles): "
        + (
            "one tips, lifts off or cannot close: the choice is not robust"
            if near == float("-inf")
            else f"smallest slip margin {near:.4g} N"
        )
        + "\n"
    )
    return 0


def add_parsers(sub) -> None:
    """The ``leg`` command group."""
    leg = sub.add_parser(
        "leg",
        help="the planar leg mechanism of seed 001 sect. 8",
        description="The planar leg mechanism of seed 001 sect. 8 (kind leg_mechanism): "
        "kinematics with the rolling sole, forces with inertia, slip and tipping over a stance "
        "phase, and the choice of the sole.",
    )
    leg_sub = leg.add_subparsers(dest="leg_command", metavar="LEG_COMMAND", parser_class=Parser)
    leg_sub.required = True
    p = leg_sub.add_parser(
        "step",
        help="angles, ground and pin forces, drive moments and margins over a stance phase",
        description="One stance phase: loop closure with the sole rolling without slip, "
        "kinetostatics with inertia (seed 001 eqs. (26)-(30)), slip (mu N - |T|), lift-off "
        "and tipping per instant.",
    )
    p.add_argument("robot", help="leg mechanism: shipped name (leg_mechanism) or YAML path")
    p.add_argument("--terrain", required=True, help="plane or stairs terrain: name or YAML path")
    p.add_argument(
        "--speed",
        type=SPEED,
        help=f"mean hip speed [m/s], {SPEED.numeric.bounds[0]} (default: the file's)",
    )
    p.add_argument(
        "--instants",
        type=bounded_int(2, MAX_LEG_INSTANTS),
        help="number of instants (default: the file's step.instants)",
    )
    p.add_argument("--json", action="store_true", help="the whole result as JSON on stdout")
    p.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        help=f"write {', '.join(STEP_FILES)} into this folder (default: none)",
    )
    p.set_defaults(func=_cmd_leg_step)
    p = leg_sub.add_parser(
        "sole-design",
        help="rank soles of the description's family by their smallest slip margin",
        description="Evaluate soles of the family and bounds of the description's sole_design "
        "over a step on each of its terrains and choose the one maximising the smallest slip "
        "margin with no tipping or lift-off (scipy.optimize within the bounds).",
    )
    p.add_argument("robot", help="leg mechanism: shipped name (leg_mechanism) or YAML path")
    p.add_argument(
        "-o", "--output", metavar="DIR", required=True, help=f"folder for {', '.join(SOLE_FILES)}"
    )
    p.set_defaults(func=_cmd_leg_sole_design)
    add_cam_parser(leg_sub)  # legforce/cli/leg_cam.py
