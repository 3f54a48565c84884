"""``envelope``: the worst of every segment, foot and joint over stances (a gait's instants) x
foothold tolerances x a friction range x a payload x a dynamic factor
(:mod:`legforce.design.design_envelope`)."""

from __future__ import annotations

import argparse
import sys

from legforce.cli.common import (
    UsageError,
    add_json_output,
    emit,
    guard_output,
    load_robot_arg,
    load_terrain_arg,
    stance_from_args,
)
from legforce.cli.numbers import (
    POSITION,
    TERRAIN_STIFFNESS,
    Bound,
    Numeric,
    checked_text,
    number,
    parse_numbers,
    parse_stiffness,
    usage_error,
)
from legforce.core.limits import FOOTHOLD_ERROR_MAX_M, LOAD_MAX_N, MU_MAX

#: A foothold tolerance [m]: within the linear model's foothold errors (legforce.core.limits).
TOLERANCE = Bound(0.0, FOOTHOLD_ERROR_MAX_M, unit="m")
#: A friction coefficient of the range [-].
MU_BOUND = Bound(0.0, MU_MAX, low_open=True)
#: A payload's weight [N].
PAYLOAD_BOUND = Bound(0.0, LOAD_MAX_N, low_open=True, unit="N")
#: The dynamic factor [-]: 1 (static) to 10 (far beyond walking's).
DYNAMIC_BOUND = Bound(1.0, 10.0)


def parse_tolerance(text: str) -> tuple[float, float, float]:
    """``DX,DY,DZ`` [m]: each foot's foothold tolerance in its contact frame."""
    dx, dy, dz = parse_numbers(text, ("DX", "DY", "DZ"), (TOLERANCE,) * 3)
    return dx, dy, dz


def parse_mu_range(text: str) -> tuple[float, float]:
    """``LO,HI``, ``LO <= HI``."""
    lo, hi = parse_numbers(text, ("LO", "HI"), (MU_BOUND, MU_BOUND))
    if lo > hi:
        raise ValueError(f"expected LO <= HI, got {text!r}")
    return lo, hi


def parse_payload(text: str) -> tuple[float, tuple[float, ...]]:
    """``N@X,Y,Z``: a payload's weight [N] (straight down) at a point [m]."""
    weight, sep, point = text.partition("@")
    if not sep or len(point.split(",")) != 3:
        raise ValueError(f"expected N@X,Y,Z (a weight in newtons at metres), got {text!r}")
    (value,) = parse_numbers(weight, ("N",), (PAYLOAD_BOUND,))
    return value, parse_numbers(point, ("X", "Y", "Z"), (POSITION,) * 3)


TOLERANCE_TYPE = checked_text(
    parse_tolerance, Numeric("{},{},{}", ("0", "0", "0.0001"), (TOLERANCE,) * 3)
)
MU_RANGE_TYPE = checked_text(parse_mu_range, Numeric("{},{}", ("0.4", "0.8"), (MU_BOUND,) * 2))
PAYLOAD_TYPE = checked_text(
    parse_payload,
    Numeric("{}@{},{},{}", ("20", "0", "0", "0.1"), (PAYLOAD_BOUND,) + (POSITION,) * 3),
)


def _stances(args: argparse.Namespace) -> list:
    """(label, placement) of the placed stance or of every instant of ``--gait``."""
    if args.gait is None:
        return [("stance", stance_from_args(args))]
    from legforce.cli.gait import gait_stances

    robot, surface = load_robot_arg(args.robot), load_terrain_arg(args.terrain)
    stances, failed = gait_stances(args, robot, surface)
    if failed:
        from legforce.core.errors import AnalysisError

        label, reason = next(iter(failed.items()))
        raise AnalysisError(f"{len(failed)} instant(s) could not be placed ({label}: {reason})")
    return [(s.label, s.placement) for s in stances]


def envelope_options(args: argparse.Namespace):
    """The :class:`~legforce.design.design_envelope.EnvelopeOptions` of the envelope's options
    (:func:`add_envelope_options`)."""
    import numpy as np

    from legforce.beams.structure import TerrainCompliance
    from legforce.design.design_envelope import EnvelopeOptions
    from legforce.forces import ExternalLoad

    payload = None
    if args.payload is not None:
        weight, point = usage_error(parse_payload, "--payload", args.payload)
        payload = ExternalLoad(force=np.array([0.0, 0.0, -weight]), point=np.array(point))
    springs = None
    if args.terrain_stiffness is not None:
        k_n, k_t = usage_error(parse_stiffness, "--terrain-stiffness", args.terrain_stiffness)
        springs = TerrainCompliance(k_n=k_n, k_t=k_t)
    return EnvelopeOptions(
        foothold_tolerance_m=usage_error(
            parse_tolerance, "--foothold-tolerance", args.foothold_tolerance
        ),
        mu_range=None
        if args.mu_range is None
        else usage_error(parse_mu_range, "--mu-range", args.mu_range),
        payload=payload,
        dynamic_factor=args.dynamic_factor,
        terrain_compliance=springs,
    )


def _cmd_envelope(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.design.design_envelope import envelope

    guard_output(args.output, args.robot, args.terrain)
    if args.gait is not None and (args.support is not None or args.at is not None):
        raise UsageError("--support, --at: the placed stance's options do not apply with --gait")
    options = envelope_options(args)
    stances = _stances(args)
    found = envelope(stances, options)
    document = {"robot": stances[0][1].robot.name, "terrain": stances[0][1].surface.name,
                "stances": [label for label, _ in stances], **found.to_dict()}  # fmt: skip
    if args.json or args.output:
        emit(to_json(document), args.output)
    else:
        sys.stdout.write(_table(document))
    return 0


def _value(peak, fmt: str) -> str:
    if peak is None:
        return "no section"
    value = peak["value"]
    return "inf" if value is None else format(value, fmt)


def _case(peak) -> str:
    if peak is None:
        return "-"
    case = peak["case"]
    moved = [f"{foot} {1e3 * v[2]:+.3g}" for foot, v in case["foothold_offsets_m"].items()
             if any(v)]  # fmt: skip
    text = str(case["stance"])
    if moved:
        text += ", n offsets [mm] " + " ".join(moved)
    return text + (", payload" if case["payload"] else "")


def _table(document: dict) -> str:
    """The envelope as text: segments, feet and joints, each with its governing case."""
    ranges = document["ranges"]
    lines = [
        f"{document['robot']} on {document['terrain']}: {len(document['stances'])} stance(s), "
        f"{document['cases']} cases (foothold tolerance {ranges['foothold_tolerance_m']} m, "
        f"mu range {ranges['mu_range'] or 'the descriptions'}, dynamic factor "
        f"{ranges['dynamic_factor']:g}{', payload carried or not' if ranges['payload'] else ''})",
        "",
        f"{'segment':<12} {'utilisation [-]':>16} {'compression [N]':>16} {'moment [N m]':>13}"
        "  governing case (utilisation)",
    ]
    for key, row in document["segments"].items():
        lines.append(
            f"{key:<12} {_value(row['utilisation'], '.4f'):>16} "
            f"{_value(row['compression_N'], '.3f'):>16} {_value(row['moment_Nm'], '.4f'):>13}  "
            f"{_case(row['utilisation'] or row['moment_Nm'])}"
        )
    lines += ["", f"{'foot':<6} {'least N [N]':>12} {'friction use [-]':>17}  governing case"]
    for name, row in document["feet"].items():
        least, use = _value(row["min_normal_N"], ".3f"), _value(row["friction_use"], ".4f")
        lines.append(f"{name:<6} {least:>12} {use:>17}  {_case(row['friction_use'])}")
    lines += [
        "",
        f"{'joint':<10} {'|axial| [N]':>12} {'radial [N]':>11} {'tilting [N m]':>14} "
        f"{'|torque| [N m]':>15}",
    ]
    for name, row in document["joints"].items():
        cells = [_value(row[p], f) for p, f in
                 (("axial_N", ".3f"), ("radial_N", ".3f"), ("tilting_Nm", ".4f"),
                  ("torque_Nm", ".4f"))]  # fmt: skip
        lines.append(f"{name:<10} {cells[0]:>12} {cells[1]:>11} {cells[2]:>14} {cells[3]:>15}")
    lines += ["", f"exact: {document['exact']}; the frame's buckling is not in the envelope"]
    return "\n".join(lines) + "\n"


def add_envelope_options(p: argparse.ArgumentParser) -> None:
    """The case ranges (shared with ``size --envelope``)."""
    p.add_argument(
        "--foothold-tolerance",
        type=TOLERANCE_TYPE,
        default="0,0,0",
        metavar="DX,DY,DZ",
        help=f"each support foot anywhere within +- these in its contact frame (t1, t2, n) "
        f"[m], each {TOLERANCE} (default 0,0,0)",
    )
    p.add_argument(
        "--mu-range",
        type=MU_RANGE_TYPE,
        metavar="LO,HI",
        help=f"friction coefficients' range, each {MU_BOUND}, LO <= HI (default: the "
        "descriptions')",
    )
    p.add_argument(
        "--payload",
        type=PAYLOAD_TYPE,
        metavar="N@X,Y,Z",
        help=f"a payload's weight [N], {PAYLOAD_BOUND}, at a point [m], each {POSITION}, "
        "carried or not (default: none)",
    )
    p.add_argument(
        "--dynamic-factor",
        type=number(DYNAMIC_BOUND, "1.5", "the dynamic factor must be"),
        default=1.5,
        metavar="F",
        help=f"every load times F, {DYNAMIC_BOUND} (default 1.5: legforce's choice, see "
        "legforce/design/design_envelope.py; give a measured one)",
    )


def add_parsers(sub, stance: argparse.ArgumentParser) -> None:
    """The ``envelope`` sub-parser."""
    from legforce.cli.gait import add_gait_options

    p = sub.add_parser(
        "envelope",
        parents=[stance],
        help="the worst of every segment, foot and joint over a design's cases",
        description="Design envelope: the worst utilisation, compression and moment of every "
        "segment, the least normal force and largest friction use of every foot, the largest "
        "load of every joint, each with its governing case, over the placed stance (or every "
        "instant of --gait) x each support foot anywhere within --foothold-tolerance x the "
        "friction range x the payload carried or not x the dynamic factor. Exact (every vertex "
        "of the tolerance box enumerated; the flexibility method's forces are linear in the "
        "footholds). Exit 1 where a foot would pull the ground within the tolerance.",
    )
    add_envelope_options(p)
    p.add_argument(
        "--terrain-stiffness",
        type=TERRAIN_STIFFNESS,
        metavar="KN,KT",
        help="terrain springs at every contact, normal and tangential [N/m] (default: rigid)",
    )
    p.add_argument(
        "--gait",
        help="every instant of this gait (tripod, wave, swinging) with the gait options below "
        "(default: none, the placed stance)",
    )
    add_gait_options(p)
    add_json_output(p, "the envelope as JSON")
    p.set_defaults(func=_cmd_envelope)
