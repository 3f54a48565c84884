"""``wmr max-step``: the largest riser of the march, and with ``--dynamic`` MuJoCo's beside it."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from legforce.cli.common import UsageError, emit, finite_float, guard_output
from legforce.cli.numbers import Bound, list_type, parse_list
from legforce.core.progress import cli_progress

#: ``--time-constants``: MuJoCo needs at least two timesteps (0.25 ms); 1 s is a tyre of mush
TIME_CONSTANT = Bound(0.0005, 1.0, unit="s")
#: at most this many contact settings in one ``--dynamic`` run (each costs about 2 min)
MAX_TIME_CONSTANTS = 5
#: the default contact time constant [s]: the soft tyre of ``wmr simulate``
#: (:data:`legforce.wmr.mjcf.SOFT_TYRE`; tests/test_wmr_step.py holds the two equal), for the help
SOFT_TYRE_S = 0.1
#: ``--impratio``: MuJoCo's range of useful values (its default 1)
IMPRATIO_MAX = 100.0


def add_dynamic_options(p: argparse.ArgumentParser) -> None:
    """``--dynamic``, ``--time-constants``, ``--impratio`` of ``wmr max-step``."""
    p.add_argument(
        "--dynamic",
        action="store_true",
        help="also find the largest riser MuJoCo climbs (pip install legforce[sim]; about 2 min "
        "per contact setting): the same scan every 10 mm, bisected to 1 mm",
    )
    p.add_argument(
        "--time-constants",
        type=list_type(TIME_CONSTANT, ("0.02", "0.1"), MAX_TIME_CONSTANTS),
        help="with --dynamic: the contacts' solref time constants [s], 1 to "
        f"{MAX_TIME_CONSTANTS} comma-separated, each {TIME_CONSTANT} (default {SOFT_TYRE_S:g}, "
        "the soft tyre of wmr simulate; MuJoCo's own is 0.02); one limit each, the robust one "
        "the least",
    )
    p.add_argument(
        "--impratio",
        type=finite_float(1.0, IMPRATIO_MAX, low_inclusive=True, high_inclusive=True),
        help=f"with --dynamic: the friction cones' impratio, in [1, {IMPRATIO_MAX:g}] (default 1)",
    )


def _limit_text(limit, R_m: float) -> str:
    """``climbs every riser up to ... ; fails at ... ; gap: ...`` of a MaxStep."""
    text = f"climbs every riser up to {1e3 * limit.height_m:.1f} mm = {limit.height_m / R_m:.2f} R"
    if limit.first_failure_m is not None:
        text += f"; fails at {1e3 * limit.first_failure_m:.1f} mm ({limit.first_failure})"
    if limit.climbs_again_m:
        text += (
            f"; gap: climbs again at {len(limit.climbs_again_m)} higher scanned risers "
            f"({1e3 * limit.climbs_again_m[0]:.1f} .. {1e3 * limit.climbs_again_m[-1]:.1f} mm)"
        )
    return text


def cmd_wmr_max_step(args: argparse.Namespace, wmr_inputs: Callable) -> int:
    from legforce.core.io import to_json
    from legforce.wmr.climb import max_step

    pairs = (("--time-constants", args.time_constants), ("--impratio", args.impratio))
    given = [option for option, value in pairs if value is not None]
    if given and not args.dynamic:
        raise UsageError(f"{', '.join(given)}: only with --dynamic (the MuJoCo limit's contacts)")
    guard_output(args.output, args.robot, args.stair)
    design, profile, mu = wmr_inputs(args)
    dynamic = []
    if args.dynamic:
        from legforce.wmr.dynamic_step import dynamic_max_steps
        from legforce.wmr.mjcf import SOFT_TYRE, ContactSettings
        from legforce.wmr.simulate import import_mujoco

        import_mujoco()  # missing: one line, exit 2, before the march's scan
        text = args.time_constants or repr(SOFT_TYRE.time_constant_s)
        impratio = SOFT_TYRE.impratio if args.impratio is None else args.impratio
        constants = parse_list(text, TIME_CONSTANT, MAX_TIME_CONSTANTS)
        contacts = [ContactSettings(t, impratio=impratio) for t in constants]
    found = max_step(design, profile, mu, progress=cli_progress("legforce wmr max-step", "climbs"))
    if args.dynamic:
        progress = cli_progress("legforce wmr max-step --dynamic", "simulations")
        dynamic = dynamic_max_steps(design, profile, mu, contacts, progress=progress)
    from legforce.wmr.climb import drive_assumed

    assumes = drive_assumed(design)
    doc = {
        "drive": design.drive,
        "verdict_assumes": assumes,
        "max_riser_m": found.height_m,
        "max_riser_over_R": found.height_m / design.R,
        "first_failure_riser_m": found.first_failure_m,
        "first_failure": found.first_failure,
        "climbs_again_above_m": list(found.climbs_again_m),
        "scanned_risers_m": list(found.scanned_m),
        "mu": mu,
        "tread_m": profile.tread_length_m,
    }
    if dynamic:
        doc["dynamic"] = [d.to_dict() for d in dynamic]
        doc["dynamic_max_riser_m"] = min(d.limit.height_m for d in dynamic)
    if args.json or args.output:
        emit(to_json(doc), args.output)
        return 0
    head = f"design {design.name} on {1e3 * profile.tread_length_m:.0f} mm treads, mu {mu:g}:"
    if not dynamic:
        sys.stdout.write(f"{head} {_limit_text(found, design.R)}\n  assumes {assumes}\n")
        return 0
    march_text = _limit_text(found, design.R)
    lines = [
        head,
        f"  march (quasi-static, every 2.5 mm, to 0.1 mm): {march_text}",
        f"    assumes {assumes}",
    ]
    lines.append(
        "  MuJoCo drives the wheels at one rim speed (velocity actuators, no torque limit)"
    )
    for d in dynamic:
        c = d.contact
        lines.append(
            f"  MuJoCo (contact time constant {c.time_constant_s:g} s, impratio {c.impratio:g}; "
            f"every {1e3 * d.scan_step_m:g} mm, to {1e3 * d.tolerance_m:g} mm): "
            + _limit_text(d.limit, design.R)
        )
    if len(dynamic) > 1:
        least = doc["dynamic_max_riser_m"]
        lines.append(
            f"  MuJoCo over the {len(dynamic)} settings: every riser up to {1e3 * least:.1f} mm"
        )
    sys.stdout.write("\n".join(lines) + "\n")
    return 0
