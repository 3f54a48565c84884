"""``capacity``: the largest payload or push a stance carries before its first limit, and the
least friction it needs (:mod:`legforce.carry`)."""

from __future__ import annotations

import argparse
import sys

from legforce.cli.common import UsageError, add_json_output, emit, guard_output, stance_from_args
from legforce.cli.numbers import DIRECTION, XYZ, parse_direction, parse_xyz, usage_error

#: the limit names ``--limits`` takes (legforce.carry.elastic.LIMITS, not imported to build
#: the parser)
LIMIT_NAMES = ("friction", "lift-off", "torque")


def _limits(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",")) if text != "all" else LIMIT_NAMES
    unknown = [n for n in names if n not in LIMIT_NAMES]
    if unknown or not names:
        raise UsageError(
            f"--limits {text!r}: expected all or a comma list of {', '.join(LIMIT_NAMES)} "
            "(strength and tip: not built yet)"
        )
    return names


def _cmd_capacity(args: argparse.Namespace) -> int:
    from legforce.carry import capacity
    from legforce.core.io import to_json

    limits = _limits(args.limits)
    direction = None if args.direction is None else usage_error(
        parse_direction, "--direction", args.direction)  # fmt: skip
    point = None if args.payload_at is None else usage_error(
        parse_xyz, "--payload-at", args.payload_at)  # fmt: skip
    if args.query == "push" and direction is None:
        raise UsageError("--query push needs --direction DX,DY,DZ (horizontal)")
    if args.query != "payload" and args.payload_at is not None:
        raise UsageError(f"--payload-at: only for --query payload (a {args.query} has none)")
    guard_output(args.output, args.robot, args.terrain)
    placement = stance_from_args(args)
    answer = capacity(placement, args.query, "elastic", limits, direction, point)
    if args.json or args.output:
        emit(to_json(answer.to_dict()), args.output)
    else:
        sys.stdout.write(_text(answer, placement))
    return 0


def _text(answer, placement) -> str:
    """The answer, the limit reached and every limit's use there."""
    head = f"robot {placement.robot.name} on {placement.surface.name}, model elastic"
    if answer.query == "friction":
        lines = [head, f"least friction coefficient needed: {answer.value:.4g} (at foot "
                 f"{answer.limit.what})", "", "foot   T/N [-]"]  # fmt: skip
        lines += [f"{m.what:<6} {m.use:.4g}" for m in answer.margins]
        return "\n".join(lines) + "\n"
    what = "payload" if answer.query == "payload" else "push"
    if answer.limit is None:
        lines = [head, f"{what}: no limit considered is reached along this direction"]
    else:
        first = answer.limit
        worn = " (exceeded by the stance's own weight)" if answer.exceeded_unloaded else ""
        lines = [
            head,
            f"{what}: {answer.value:.4g} N along {_rounded(answer.direction)} at "
            f"{_rounded(answer.point)} m, limited by {first.kind} at {first.what}{worn}",
            f"equilibrium residual {answer.solution.residual.relative:.2e} of the weight",
        ]
    lines += ["", "limit      what        reached at [N]  use at the answer [-]"]
    for m in sorted(answer.margins, key=lambda m: (m.at_N is None, m.at_N or 0.0)):
        at = "never" if m.at_N is None or m.at_N == float("inf") else f"{m.at_N:.4g}"
        use = "-" if m.use is None else f"{m.use:.4f}"
        lines.append(f"{m.kind:<10} {m.what:<11} {at:>14}  {use:>21}")
    lines += ["", "use: friction T/(mu N), torque |tau|/effort, lift-off the share of the "
              "normal force gone (1: the foot lifts)"]  # fmt: skip
    return "\n".join(lines) + "\n"


def _rounded(vector) -> list[float]:
    return [round(float(v), 4) + 0.0 for v in vector]  # + 0.0: no -0.0


def add_parsers(sub, stance: argparse.ArgumentParser) -> None:
    """The ``capacity`` sub-parser."""
    p = sub.add_parser(
        "capacity",
        parents=[stance],
        help="the largest payload or push before the first limit; the least friction needed",
        description="Keep the stance and load it more until a limit is reached: a foot slips "
        "(the exact friction cone) or lifts off, or a joint reaches its effort limit; the foot "
        "forces are the flexibility method's (a position-controlled robot), linear in the load, "
        "so each limit is a closed form. The strength, tip and slope limits and the best model "
        "of a force-controlled robot are not built yet.",
    )
    p.add_argument(
        "--query",
        choices=["payload", "push", "friction"],
        default="payload",
        help="payload (a load along --direction, default down, at --payload-at, default the "
        "centre of mass), push (a horizontal force at the centre of mass along --direction) or "
        "friction (the least friction coefficient the stance needs)",
    )
    p.add_argument(
        "--limits",
        default="all",
        help=f"all, or a comma list of {', '.join(LIMIT_NAMES)} (default all)",
    )
    p.add_argument(
        "--payload-at",
        type=XYZ,
        help="the payload's point X,Y,Z [m], world (default: the centre of mass)",
    )
    p.add_argument(
        "--direction",
        type=DIRECTION,
        help="the load's direction DX,DY,DZ, world (default: straight down for a payload; a "
        "push needs one, horizontal)",
    )
    add_json_output(p)
    p.set_defaults(func=_cmd_capacity)
