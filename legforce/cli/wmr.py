"""``wmr forces|climb|max-step|optimize|simulate``: the stair-climbing wheeled robot of seed 000."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from legforce.cli.common import (
    FINITE,
    MAX_EVALUATIONS,
    MAX_THETA_SAMPLES,
    MAX_WEIGHTS,
    MAX_WORKERS,
    Parser,
    UsageError,
    add_json_output,
    bounded_int,
    emit,
    finite_float,
    guard_folder,
    guard_output,
    load_terrain_arg,
)
from legforce.constants import DE_MIN_POPULATION as MIN_POPULATION
from legforce.progress import cli_progress

#: Files ``wmr optimize`` writes into its folder.
OPTIMIZE_FILES = (
    "compromise.yaml",
    "compromise_climb.png",
    "pareto.json",
    "pareto.csv",
    "pareto.png",
)


def _theta_range(text: str) -> np.ndarray:
    """``START:STOP:STEP`` in degrees (STOP included when on the grid) -> radians."""
    parts = text.split(":")
    try:
        start, stop, step = (float(v) for v in parts)
    except ValueError:
        raise UsageError(f"--theta1: expected START:STOP:STEP in degrees, got {text!r}") from None
    if step <= 0 or stop < start or not all(np.isfinite([start, stop, step])):
        raise UsageError(f"--theta1: need STEP > 0 and STOP >= START, got {text!r}")
    samples = np.floor((stop - start) / step + 1e-9) + 1
    if samples > MAX_THETA_SAMPLES:
        raise UsageError(
            f"--theta1 {text}: {samples:.3g} samples, at most {MAX_THETA_SAMPLES} "
            "(a larger STEP or a shorter range)"
        )
    count = int(samples)
    return np.radians(start + step * np.arange(count))


def _cmd_wmr_forces(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.wmr.kinematics import STATES
    from legforce.wmr.kinetics import sweep_forces

    guard_output(args.output, args.robot, args.stair)
    guard_output(args.plot, args.robot, args.stair, option="--plot")
    if args.plot and args.output and Path(args.plot).resolve() == Path(args.output).resolve():
        raise UsageError(f"--plot {args.plot}: the same file as -o {args.output}")
    if args.state not in STATES:
        raise UsageError(f"--state: unknown state {args.state!r} (defined: {', '.join(STATES)})")
    state = STATES[args.state]
    if state.progress is None and args.theta1 is not None:
        raise UsageError(
            f"--theta1: state {state.name} has one configuration (the pin at its limit with "
            "three contacts); omit --theta1"
        )
    if state.progress is not None and args.theta1 is None:
        raise UsageError(f"--theta1: state {state.name} needs a range START:STOP:STEP [deg]")
    thetas = _theta_range(args.theta1) if args.theta1 is not None else None
    design, profile = _wmr_inputs(args)
    if state.progress is None:
        from legforce.wmr.kinematics import solve_point_state
        from legforce.wmr.kinetics import state_forces

        rows = [state_forces(design, solve_point_state(design, profile, state), state).to_row()]
    else:
        rows = [r.to_row() for r in sweep_forces(design, profile, state, thetas)]
    if args.plot:
        from legforce.wmr.plots import plot_forces

        plot_forces(rows, args.plot, design, state.progress or "theta1")
    if args.json or args.output:
        emit(to_json(rows), args.output)
    else:
        progress = state.progress or "theta1"
        header = f"{progress:>7} " + " ".join(
            f"{k:>8}" for k in ("F_W1", "N_W1", "F_W2", "N_W2", "F_W3", "N_W3", "margin")
        )
        lines = [f"state {args.state}, design {design.name}, mu {design.mu:g}", header]
        for row in rows:
            values = " ".join(
                f"{row.get(k, float('nan')):>8.3f}"
                for k in ("F_W1", "N_W1", "F_W2", "N_W2", "F_W3", "N_W3", "margin")
            )
            lines.append(f"{np.degrees(row[progress]):>7.2f} {values}")
        sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _wmr_inputs(args: argparse.Namespace):
    from legforce.wmr.design import load_wmr

    design = load_wmr(args.robot)
    if getattr(args, "mu", None) is not None:
        if not args.mu > 0:
            raise UsageError(f"--mu: the friction coefficient must be > 0, got {args.mu}")
        design = design.replace(mu=args.mu)
    surface = load_terrain_arg(args.stair)
    profile = getattr(surface, "profile", None)
    if profile is None:
        raise UsageError(
            f"--stair {args.stair}: terrain {surface.name} is not a stair (kind: stairs)"
        )
    return design, profile


def _climb_scan_line(scan) -> str:
    """One line of ``legforce wmr climb``: the state, where it ran, its smallest margin."""
    from legforce.wmr.kinematics import STATES

    span, progress = scan.progress_range_deg(), STATES[scan.state].progress
    if span is None:
        where = "does not occur" if scan.skipped else "not reached"
    elif progress is None:
        where = f"theta1 {span[0]:.1f} deg (one pose)"
    else:
        where = f"{progress} {span[0]:.0f}..{span[1]:.0f} deg"
    margin = f"{scan.min_margin:.3f} N" if scan.reached else "-"
    return f"  state {scan.state:<4} {where:<28} min margin {margin:<12} " + (
        "ok" if scan.passed else "FAILS"
    )


def _cmd_wmr_climb(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.wmr.climb import climb
    from legforce.wmr.kinematics import check_stair

    guard_output(args.output, args.robot, args.stair)
    design, profile = _wmr_inputs(args)
    check_stair(design, profile)
    result = climb(design, profile)
    if args.json or args.output:
        emit(to_json(result.to_dict()), args.output)
    else:
        lines = [
            f"design {design.name} on a {profile.riser_height_m:.3f} m riser "
            f"({profile.riser_height_m / design.R:.2f} R): "
            + ("climbs" if result.climbs else f"fails: {result.first_failure}")
        ]
        for scan in result.scans:
            lines.append(_climb_scan_line(scan))
        lines.append(
            "  objectives "
            + ", ".join(f"OF{k + 1} = {v:.3f} N" for k, v in enumerate(result.objectives))
        )
        sys.stdout.write("\n".join(lines) + "\n")
    return 0 if result.climbs else 1


def _cmd_wmr_max_step(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.wmr.climb import max_step

    guard_output(args.output, args.robot, args.stair)
    design, profile = _wmr_inputs(args)
    height, result = max_step(
        design, profile, progress=cli_progress("legforce wmr max-step", "climbs")
    )
    doc = {
        "max_riser_height": height,
        "over_R": height / design.R,
        "climb": result.to_dict() if result else None,
    }
    if args.json or args.output:
        emit(to_json(doc), args.output)
    else:
        sys.stdout.write(
            f"design {design.name}: largest riser climbed {height:.4f} m "
            f"= {height / design.R:.2f} R\n"
        )
    return 0


def _cmd_wmr_optimize(args: argparse.Namespace) -> int:
    import csv
    import functools
    import io

    import yaml

    from legforce.io import to_json, write_atomic
    from legforce.wmr.climb import climb
    from legforce.wmr.evaluate import default_bounds, design_from, evaluate_design
    from legforce.wmr.optimize import optimize
    from legforce.wmr.plots import plot_pareto, plot_pose_strip

    _check_optimize_counts(args)
    guard_folder(args.output, OPTIMIZE_FILES, args.robot, args.stair)
    base, profile = _wmr_inputs(args)
    folder = Path(args.output)
    evaluate = functools.partial(evaluate_design, base=base, profile=profile)
    executor = None
    if args.workers is not None:
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(max_workers=args.workers)
    try:
        result = optimize(
            evaluate,
            default_bounds(base, args.spread),
            n_weights=args.weights,
            population=args.population,
            generations=args.generations,
            seed=args.seed,
            executor=executor,
            progress=cli_progress("legforce wmr optimize", "designs"),
            initial_samples=args.initial,
            start_design={f"L{k}": base.L[k] for k in range(1, 13)},
            aspiration=(0.0, 0.0, 0.0, 0.0),  # margins below 0 N: the robot slides back
        )
    finally:
        if executor is not None:
            executor.shutdown()
    names = ("OF1", "OF2", "OF3", "OF4")
    pareto = [
        {"x": p.x, "objectives": dict(zip(names, p.objectives, strict=True)), "info": p.info}
        for p in result.pareto
    ]
    doc: dict[str, object] = {
        "base": base.name,
        "stair_riser": profile.riser_height_m,
        "seed": result.seed,
        "evaluations": result.evaluations,
        "wall_time_s": result.wall_time_s,
        "pareto": pareto,
    }
    if result.compromise is not None:
        best = design_from(result.compromise.x, base, profile)
        check = climb(best, profile)
        doc["compromise"] = {
            "x": result.compromise.x,
            "theta_max_deg": float(np.degrees(best.theta_max)),
            "climb": check.to_dict(),
        }
        spec = {
            "kind": "stair_wmr",
            "name": f"{base.name}_optimized",
            "description": f"Compromise design of legforce wmr optimize (seed {result.seed})",
            "provenance": "legforce wmr optimize; see pareto.json beside this file",
            **{f"L{k}": float(best.L[k]) for k in range(1, 13)},
            "R": best.R,
            "theta_max": float(np.degrees(best.theta_max)),
            "M_b": best.M_b,
            "M_W1": best.M_W1,
            "M_W2": best.M_W2,
            "mu": best.mu,
        }
        write_atomic(folder / "compromise.yaml", yaml.safe_dump(spec, sort_keys=False))
        plot_pose_strip(best, profile, check.scans, folder / "compromise_climb.png")
    write_atomic(folder / "pareto.json", to_json(doc))
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*names, *(f"L{k}" for k in range(1, 13)), "climbs"])
    for p in result.pareto:
        writer.writerow(
            [*p.objectives, *(p.x[f"L{k}"] for k in range(1, 13)), p.info.get("climbs")]
        )
    write_atomic(folder / "pareto.csv", buffer.getvalue())
    if result.pareto:
        compromise = np.array(result.compromise.objectives) if result.compromise else None
        objectives = np.array([p.objectives for p in result.pareto])
        plot_pareto(objectives, compromise, folder / "pareto.png", title=base.name)
    climbs = bool(result.compromise and doc["compromise"]["climb"]["climbs"])  # type: ignore[index]
    sys.stdout.write(
        f"{result.evaluations} designs evaluated in {result.wall_time_s:.1f} s; Pareto front "
        f"{len(result.pareto)} designs; compromise "
        + (("climbs" if climbs else "does not climb") if result.compromise else "none")
        + f" the {profile.riser_height_m:.3f} m riser; wrote {folder}\n"
    )
    return 0


def _cmd_wmr_simulate(args: argparse.Namespace) -> int:
    from legforce.wmr.simulate import compare, import_mujoco, simulate, state1_reference

    import_mujoco()  # one line naming the extra when mujoco is missing (exit 2)
    from legforce.wmr.sim_outputs import SIMULATE_FILES, write_outputs

    guard_folder(args.output, SIMULATE_FILES, args.robot, args.stair)
    design, profile = _wmr_inputs(args)
    if args.steps is not None and args.steps > profile.steps:
        raise UsageError(f"--steps {args.steps}: the stair {args.stair} has {profile.steps} steps")
    result = simulate(design, profile, steps=args.steps, duration_s=args.duration)
    comparison = compare(
        result,
        state1_reference(design, profile),
        name="legforce.wmr.kinetics.state_forces, state 1, at the simulated theta1",
    )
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
    agreement = (
        f"state-1 normal forces within {100 * worst:.1f} % of the quasi-static ones "
        f"({comparison['compared']} slow samples)"
        if worst is not None
        else "no slow state-1 samples to compare"
    )
    sys.stdout.write(
        f"design {design.name}, {result.steps} steps (MuJoCo): {verdict}; {agreement}; "
        f"wrote {args.output}\n"
    )
    return 0 if result.climbs else 1


def _check_optimize_counts(args: argparse.Namespace) -> None:
    """Refuse, before any work, an optimisation of more than ``MAX_EVALUATIONS`` designs."""
    from legforce.wmr.evaluate import DESIGN_VARIABLES
    from legforce.wmr.optimize import initial_sample_size, planned_evaluations

    counts = (args.weights, args.population, args.generations, args.initial)
    total = planned_evaluations(len(DESIGN_VARIABLES), *counts)
    if total > MAX_EVALUATIONS:
        initial = initial_sample_size(len(DESIGN_VARIABLES), args.population, args.initial)
        raise UsageError(
            f"initial sample {initial} + 1 + --weights {args.weights} x --population "
            f"{args.population} x (--generations {args.generations} + 1) = {total} designs: at "
            f"most {MAX_EVALUATIONS} (see the README, Command-line limits)"
        )


def add_parsers(sub) -> None:
    """The ``wmr`` command group."""
    wmr = sub.add_parser(
        "wmr",
        help="the stair-climbing wheeled robot of seed 000",
        description="The stair-climbing wheeled robot of seed 000 (kind stair_wmr): forces of "
        "a climbing state, a whole climb, the largest riser, the linkage optimisation, and a "
        "dynamic check in MuJoCo.",
    )
    wmr_sub = wmr.add_subparsers(dest="wmr_command", metavar="WMR_COMMAND", parser_class=Parser)
    wmr_sub.required = True
    p = wmr_sub.add_parser(
        "forces",
        help="wheel and pin forces of a climbing state over a range of theta1",
        description="Quasi-static forces of a climbing state (seed 000) for each progress angle.",
    )
    p.add_argument("robot", help="stair-WMR design: shipped name (stair_wmr) or YAML path")
    p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
    p.add_argument("--state", required=True, help="climbing state: 1, 3-1, 3-2, 4, 7, 10")
    p.add_argument(
        "--theta1",
        metavar="START:STOP:STEP",
        help="progress angle [deg]: theta1 in states 1, 3-2 and 4, theta2 in states 7 and 10; "
        "not for 3-1, which has one configuration (no default: required by the other states)",
    )
    p.add_argument("--mu", type=FINITE, help="friction coefficient > 0 (default: the design's)")
    p.add_argument(
        "--plot", metavar="PNG", help="also plot forces and margin against theta1 (default: no)"
    )
    add_json_output(p, "JSON rows")
    p.set_defaults(func=_cmd_wmr_forces)

    for name, func, text in (
        ("climb", _cmd_wmr_climb, "drive the robot over one step through the climbing states"),
        ("max-step", _cmd_wmr_max_step, "largest riser the design climbs (bisection), in R"),
    ):
        p = wmr_sub.add_parser(name, help=text, description=text)
        p.add_argument("robot", help="stair-WMR design: shipped name (stair_wmr) or YAML path")
        p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
        p.add_argument("--mu", type=FINITE, help="friction coefficient > 0 (default: the design's)")
        add_json_output(p)
        p.set_defaults(func=func)

    p = wmr_sub.add_parser(
        "optimize",
        help="multi-objective optimisation of the linkage (Pareto front of OF1..OF4)",
        description="Optimise L1..L12 of the design for the stair: maximise OF1..OF4 under the "
        "assembly and pin-limit constraints (theta_max from eq. 23). Evaluates --initial + 1 + "
        f"weights x population x (generations + 1) designs, at most {MAX_EVALUATIONS}.",
    )
    p.add_argument("robot", help="base stair-WMR design: shipped name or YAML path")
    p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
    p.add_argument(
        "-o", "--output", required=True, help="folder for pareto.json, .csv, .png, compromise.yaml"
    )
    p.add_argument(
        "--weights",
        type=bounded_int(1, MAX_WEIGHTS),
        default=4,
        help=f"weight vectors (DE runs), 1..{MAX_WEIGHTS} (default 4)",
    )
    p.add_argument(
        "--population",
        type=bounded_int(MIN_POPULATION, MAX_EVALUATIONS),
        default=8,
        help=f"DE population per run, >= {MIN_POPULATION} (default 8)",
    )
    p.add_argument(
        "--generations",
        type=bounded_int(1, MAX_EVALUATIONS),
        default=6,
        help="DE generations per run, >= 1 (default 6)",
    )
    p.add_argument(
        "--spread",
        type=finite_float(0.0, 1.0),
        default=0.35,
        help="bounds: base value +- spread (fraction), in (0, 1) (default 0.35)",
    )
    p.add_argument("--seed", type=bounded_int(0), default=0, help="random seed >= 0 (reproducible)")
    p.add_argument(
        "--initial",
        type=bounded_int(2, MAX_EVALUATIONS),
        help="initial Latin-hypercube sample, >= 2 (default: max(2 x population, 120))",
    )
    p.add_argument(
        "--workers",
        type=bounded_int(1, MAX_WORKERS),
        help=f"processes, 1..{MAX_WORKERS} (default: a process pool of all cores)",
    )
    p.set_defaults(func=_cmd_wmr_optimize)

    p = wmr_sub.add_parser(
        "simulate",
        help="dynamic check in MuJoCo: drive one side up the stair, compare with the quasi-static "
        "forces",
        description='Planar MuJoCo model of one side (needs pip install "legforce[sim]"): the '
        "wheels driven at a 2 cm/s rim speed up the stair; reports whether it climbs, where it "
        "stalls, and how its state-1 normal forces compare with legforce's quasi-static ones. "
        "Exit 1 when it does not climb.",
    )
    p.add_argument("robot", help="stair-WMR design: shipped name (stair_wmr) or YAML path")
    p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
    p.add_argument(
        "--steps",
        type=bounded_int(1, 1000),
        help="climbs when wheel 3 reaches tread N (default: the top landing)",
    )
    p.add_argument("--mu", type=FINITE, help="friction coefficient > 0 (default: the design's)")
    p.add_argument(
        "--duration",
        type=finite_float(0.0, 3600.0),
        help="time limit [s], in (0, 3600) (default: 1.5 x the path at the rim speed + 10 s)",
    )
    p.add_argument(
        "--no-animation", action="store_true", help="skip the animation (GIF or PNG frames)"
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="folder for simulate.json, contacts.csv, contacts.png, poses.png, animation.gif",
    )
    p.set_defaults(func=_cmd_wmr_simulate)
