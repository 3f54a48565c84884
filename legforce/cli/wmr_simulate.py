"""``wmr simulate``: the dynamic check in MuJoCo, and with ``--robust`` over the contact range
(:mod:`legforce.wmr.robust_sim`)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from legforce.cli.common import UsageError, finite_float, guard_folder
from legforce.cli.numbers import Bound, list_type, parse_list
from legforce.core.progress import cli_progress

#: the robust verdict's file in the output folder
ROBUST_FILE = "robust.json"
#: ``--rim-speeds`` [m/s]: 0.5 to 10 cm/s (the drive's default 2 cm/s)
RIM_SPEED = Bound(0.005, 0.1, unit="m/s")
MAX_RIM_SPEEDS = 5
#: ``--torque-limit`` [N m]
TORQUE_LIMIT_MAX_NM = 100.0


def add_robust_options(p: argparse.ArgumentParser) -> None:
    """``--rim-speeds`` and ``--torque-limit`` of ``wmr simulate --robust``."""
    p.add_argument(
        "--rim-speeds",
        type=list_type(RIM_SPEED, ("0.01", "0.03"), MAX_RIM_SPEEDS),
        help=f"with --robust: the drive's rim speeds [m/s], 1 to {MAX_RIM_SPEEDS} comma-separated, "
        f"each {RIM_SPEED} (default 0.02 only)",
    )
    p.add_argument(
        "--torque-limit",
        type=finite_float(0.0, TORQUE_LIMIT_MAX_NM, high_inclusive=True, unit="N m"),
        help=f"with --robust: also run every setting with the wheel motors saturating at this "
        f"torque [N m], in (0, {TORQUE_LIMIT_MAX_NM:g}] (default: unlimited only)",
    )


def cmd_wmr_simulate(args: argparse.Namespace, wmr_inputs: Callable) -> int:
    from legforce.wmr.simulate import import_mujoco, simulate

    import_mujoco()  # one line naming the extra when mujoco is missing (exit 2)
    from legforce.wmr.sim_outputs import SIMULATE_FILES, write_outputs

    guard_folder(args.output, SIMULATE_FILES, args.robot, args.stair)
    design, profile, mu = wmr_inputs(args, apply_steps=False)  # --steps: the goal tread
    if args.steps is not None and args.steps > profile.steps:
        raise UsageError(f"--steps {args.steps}: the stair {args.stair} has {profile.steps} steps")
    pairs = (("--rim-speeds", args.rim_speeds), ("--torque-limit", args.torque_limit))
    given = [option for option, value in pairs if value is not None]
    if given and not args.robust:
        raise UsageError(f"{', '.join(given)}: only with --robust (the contact range's runs)")
    if args.robust and args.drive == "torque":
        raise UsageError("--robust with --drive torque: the contact range is run with the speed "
                         "drive only; leave out one of them")  # fmt: skip
    if args.drive == "torque":
        result, comparison, drive_text = _torque_run(args, design, profile, mu)
    else:
        result = simulate(design, profile, steps=args.steps, mu=mu, duration_s=args.duration)
        comparison = _speed_comparison(result, design, profile, mu)
        drive_text = "drive speed"
    write_outputs(result, comparison, design, profile, args.output, animate=not args.no_animation)
    outcome = result.outcome
    worst = comparison["worst_rel_error"]
    if result.climbs:
        verdict = f"climbs in {outcome['t_s']:.1f} s"
    else:
        verdict = (
            f"does not climb: {outcome['result']} at {outcome['t_s']:.1f} s, wheel "
            f"{outcome['wheel']} at x = {outcome['x_m']:.3f} m on {outcome['face']}, pin P "
            f"{outcome['pin_deg']:.1f} deg (limit {np.degrees(design.theta_max):.1f})"
        )
    law = "the drive law" if args.drive == "speed" else "its commanded distribution"
    agreement = (
        f"normal forces within {100 * worst:.1f} % of the quasi-static climb's with "
        f"{law} ({comparison['compared']} slow samples)"
        if worst is not None
        else "no slow samples with a quasi-static counterpart to compare"
    )
    seed = comparison.get("seed_law", {}).get("worst_rel_error")
    if seed is not None:
        agreement += f", {100 * seed:.1f} % with the seed's law"
    lines = [
        f"design {design.name}, {result.steps} steps, mu {mu:g} (MuJoCo, {drive_text}): "
        f"{verdict}; "
        f"{agreement}; wrote {args.output}"
    ]
    robust = None
    if args.robust:
        robust = _robust(args, design, profile, mu, result)
        lines.append(_robust_line(robust))
        lines[-1] += f"; wrote {Path(args.output) / ROBUST_FILE}"
    sys.stdout.write("\n".join(lines) + "\n")
    return 0 if result.climbs and (robust is None or robust.climbs) else 1


def _speed_comparison(result, design, profile, mu) -> dict:
    """The speed drive's run against the march with the drive law, the seed's law and state 1."""
    from legforce.wmr.sim_compare import compare, march_reference, state1_reference

    comparison = compare(
        result,
        march_reference(design, profile, mu, law="drive"),  # the same stair as the MJCF's
        name="legforce.wmr.march with the drive law (the quasi-static climb, wheels at one "
        "speed), same contact set, at the simulated pose",
    )
    comparison["seed_law"] = compare(
        result,
        march_reference(design, profile, mu),
        name="legforce.wmr.march with the seed's friction law, same contact set",
    )
    comparison["state1"] = compare(
        result,
        state1_reference(design.replace(mu=mu), profile),
        name="legforce.wmr.kinetics.state_forces, state 1, at the simulated theta1",
    )
    return comparison


def _torque_run(args, design, profile, mu):
    """The torque drive's run (:mod:`legforce.wmr.torque_drive`), its comparison with the
    march's commanded distribution, and the drive's description with the speed loop's share."""
    from legforce.wmr.sim_compare import compare
    from legforce.wmr.torque_drive import simulate_torque_drive, torque_reference

    result, controller, climb = simulate_torque_drive(
        design, profile, steps=args.steps, mu=mu, duration_s=args.duration
    )
    comparison = compare(
        result,
        torque_reference(climb),
        name="legforce.wmr.march with the seed's law and its redistribution (the torques "
        "commanded), same faces, at the simulated progress",
    )
    median, largest = controller.feedback_share
    comparison["torque_drive"] = {
        "march_climbs": climb.climbs,
        "feedback_share_median": median,
        "feedback_share_max": largest,
    }
    text = (
        f"drive torque: the march's wheel torques, a speed loop adding a median "
        f"{100 * median:.0f} % of the torque"
    )
    return result, comparison, text


def _robust(args, design, profile, mu, result):
    from legforce.core.io import to_json, write_atomic
    from legforce.wmr.mjcf import DEFAULT_RIM_SPEED_M_S, SOFT_TYRE
    from legforce.wmr.robust_sim import simulate_robust

    progress = cli_progress("legforce wmr simulate --robust", "settings")
    speeds = (
        parse_list(args.rim_speeds, RIM_SPEED, MAX_RIM_SPEEDS)
        if args.rim_speeds
        else (DEFAULT_RIM_SPEED_M_S,)
    )
    limits = (None,) if args.torque_limit is None else (None, args.torque_limit)
    robust = simulate_robust(
        design, profile, args.steps, mu, done={SOFT_TYRE: result}, progress=progress,
        rim_speeds_m_s=speeds, torque_limits_Nm=limits,
    )  # fmt: skip
    write_atomic(Path(args.output) / ROBUST_FILE, to_json(robust.to_dict()))
    return robust


def _robust_line(robust) -> str:
    """``robust (range): climbs at k of n settings; ...`` with the failures and the chatter."""
    runs = robust.runs
    climbed = sum(r.outcome == "climbs" for r in runs)
    text = f"robust ({robust.range_text()}): climbs at {climbed} of {len(runs)} settings"
    failed = [r for r in runs if r.outcome != "climbs"]
    if failed:
        text += "; " + ", ".join(
            f"{r.outcome} at {r.setting()} (t = {r.t_s:.1f} s)" for r in failed
        )
    noisy = [r for r in runs if not r.quiet]
    if noisy:
        worst = max(noisy, key=lambda r: r.chatter_per_s)
        text += (
            f"; chatter at {len(noisy)} settings (worst {worst.chatter_per_s:.1f} normal-force "
            f"reversals/s at {worst.setting()})"
        )
    return text


def confirm_corners(design, cases) -> tuple[list[str], list[dict], bool]:
    """``wmr robust --confirm``: the set's corner flights (:func:`~legforce.wmr.robust_sim.
    corner_cases`) simulated over the contact range; the text lines, the JSON rows and whether
    every one climbs at every setting."""
    from legforce.wmr.robust_sim import corner_cases, simulate_robust
    from legforce.wmr.simulate import import_mujoco

    import_mujoco()
    corners = corner_cases(cases)
    progress = cli_progress("legforce wmr robust --confirm", "flights")
    rows, lines, ok = [], [], True
    for k, case in enumerate(corners):
        progress(k, len(corners))
        robust = simulate_robust(design, case.profile(), case.steps, case.mu)
        ok = ok and robust.climbs
        rows.append({"riser_m": case.riser_m, "tread_m": case.tread_m, "mu": case.mu,
                     "steps": case.steps, **robust.to_dict()})  # fmt: skip
        lines.append(f"  {case}: {_robust_line(robust)}")
    progress(len(corners), len(corners))
    head = (
        f"  MuJoCo (drive speed, wheels at one rim speed), the set's {len(corners)} corner "
        "flights over the contact range:"
    )
    return [head, *lines], rows, ok
