"""``wmr forces|climb|max-step|optimize|simulate``: the stair-climbing wheeled robot of seed 000."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from legforce.cli.common import (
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
from legforce.cli.numbers import (
    ANGLE_BOUND,
    MU,
    SEED_MAX,
    Bound,
    Numeric,
    checked_text,
    list_type,
    parse_list,
    parse_numbers,
    usage_error,
)
from legforce.core.constants import DE_MIN_POPULATION as MIN_POPULATION
from legforce.core.errors import AnalysisError, InputError
from legforce.core.limits import ANGLE_MAX
from legforce.core.progress import cli_progress

#: The bound of ``--mu`` as the help says it.
MU_TEXT = str(MU.numeric.bounds[0])  # type: ignore[attr-defined]
#: Files ``wmr optimize`` writes into its folder.
OPTIMIZE_FILES = (
    "compromise.yaml",
    "compromise_climb.png",
    "pareto.json",
    "pareto.csv",
    "pareto.png",
)


#: The step of ``--theta1`` [deg]: positive, at most the range of any angle.
THETA_STEP = Bound(0.0, 2 * ANGLE_MAX, low_open=True, unit="deg")


def theta_range(text: str) -> np.ndarray:
    """``START:STOP:STEP`` in degrees (STOP included when on the grid) -> radians; each within
    its bound, at most :data:`MAX_THETA_SAMPLES` samples (``ValueError`` otherwise)."""
    if len(text.split(":")) != 3:
        raise ValueError(f"expected START:STOP:STEP in degrees, got {text!r}")
    start, stop, step = parse_numbers(
        text, ("START", "STOP", "STEP"), (ANGLE_BOUND, ANGLE_BOUND, THETA_STEP), sep=":"
    )
    if stop < start:
        raise ValueError(f"need STEP > 0 and STOP >= START, got {text!r}")
    samples = np.floor((stop - start) / step + 1e-9) + 1
    if samples > MAX_THETA_SAMPLES:
        raise ValueError(
            f"{text}: {samples:.3g} samples, at most {MAX_THETA_SAMPLES} "
            "(a larger STEP or a shorter range)"
        )
    return np.radians(start + step * np.arange(int(samples)))


THETA = checked_text(
    theta_range, Numeric("{}:{}:{}", ("0", "10", "5"), (ANGLE_BOUND, ANGLE_BOUND, THETA_STEP))
)
#: The stair set of ``wmr optimize`` and ``wmr robust``: risers in wheel radii R, treads [m] and
#: friction coefficients. The ranges are legforce's choice since the set was added (commit
#: 5957650; 1.05 R was max-step's lowest riser then), around the seed's 2-3 R and 0.22-0.30 m.
RISER_R = Bound(1.05, 6.0, unit="R")
TREAD_M = Bound(0.1, 1.0, unit="m")
SET_MU = Bound(0.05, 2.0)
#: Most values of each list of the stair set (the set is their product).
MAX_SET_VALUES = 20
#: ``--tyre-stiffness`` [N/m]: from a tyre of mush to a steel wheel's contact (the tyre law,
#: legforce/wmr/tyre_law.py, takes 3e4 N/m, a 60 Shore A rubber patch)
TYRE_STIFFNESS_MIN, TYRE_STIFFNESS_MAX = 1e2, 1e9
TYRE_STIFFNESS = finite_float(
    TYRE_STIFFNESS_MIN, TYRE_STIFFNESS_MAX, low_inclusive=True, high_inclusive=True, unit="N/m"
)


def _cmd_wmr_forces(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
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
    thetas = None if args.theta1 is None else usage_error(theta_range, "--theta1", args.theta1)
    design, profile, _ = _wmr_inputs(args)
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


def _wmr_inputs(args: argparse.Namespace, apply_steps: bool = True):
    """The design, the stair profile and the friction coefficient of the wheels on the stair:
    ``--mu``, else the stair file's ``mu`` (the surface's; the design's own ``mu`` is its
    nominal value for the state tables of ``wmr forces``)."""
    from legforce.wmr.design import load_wmr

    design = load_wmr(args.robot)
    if getattr(args, "mu", None) is not None:  # bounded by its type (legforce.cli.numbers.MU)
        design = design.replace(mu=args.mu)
    surface = load_terrain_arg(args.stair)
    profile = getattr(surface, "profile", None)
    if profile is None:
        raise UsageError(
            f"--stair {args.stair}: terrain {surface.name} is not a stair (kind: stairs)"
        )
    steps = getattr(args, "steps", None)
    if steps is not None and apply_steps:
        profile = replace(profile, steps=steps)
    mu = args.mu if getattr(args, "mu", None) is not None else float(surface.friction.default)
    return design, profile, mu


def _climb_lines(result) -> list[str]:
    """The text report of ``legforce wmr climb``: outcome, events with units, objectives."""
    from legforce.wmr.climb import OBJECTIVE_STATES, drive_assumed, objectives, tyre_lines

    design, p = result.design, result.profile
    failure = result.failure
    head = (
        f"design {design.name} on {p.steps} step(s) of {1e3 * p.riser_height_m:.1f} mm riser "
        f"({p.riser_height_m / design.R:.2f} R) / {1e3 * p.tread_length_m:.0f} mm tread, "
        f"mu {result.mu:g}, theta_max {np.degrees(design.theta_max):.2f} deg: "
    )
    if result.climbs:
        head += "climbs onto the landing"
        if result.periodic_from_step is not None:
            head += f" (periodic from step {result.periodic_from_step + 1})"
    else:
        where = f" at progress {failure.progress_m:.4f} m" if failure else ""
        head += f"FAILS ({failure.kind if failure else '?'}){where}: "
        head += failure.detail if failure else "did not arrive"
    lines = [
        head,
        f"  assumes {drive_assumed(design, result.law)}",
        f"  {'progress [m]':>12}  {'event':<12} {'state':<5} contact set after",
    ]
    label_at = {}
    for sample in result.samples:
        label_at.setdefault(round(sample.progress_m, 9), sample.label)
    for event in result.events:
        if event.failure:
            continue
        lines.append(
            f"  {event.progress_m:>12.6f}  {event.kind:<12} "
            f"{_label_after(result, event):<5} {event.after}"
        )
    redistributed = [s for s in result.samples if s.contact_set.law == "cone"]
    if redistributed:
        lines.append(
            f"  {len(redistributed)} of {len(result.samples)} poses with the wheel torques "
            "redistributed inside the friction cones (the seed's law would make a support or "
            "the stop pull there; --seed-law keeps it)"
        )
    lines += tyre_lines(result)
    tyre = any(s.forces.law in ("tyre", "servo") for s in result.samples)
    for name, value in objectives(result).items():
        labels, wheel = OBJECTIVE_STATES[name]
        text = f"{value:.3f} N" if np.isfinite(value) else "state not reached"
        text = "n/a with the tyre law (no climbing wheel)" if tyre else text
        lines.append(
            f"  {name} (state {'/'.join(labels)}, wheel {wheel}): worst margin mu N - F = {text}"
        )
    return lines


def _label_after(result, event) -> str:
    for sample in result.samples:
        if sample.progress_m >= event.progress_m - 1e-12 and str(sample.contact_set) == event.after:
            return sample.label
    return "-"


def _cmd_wmr_climb(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.wmr.climb import climb, climb_to_dict

    guard_output(args.output, args.robot, args.stair)
    design, profile, mu = _wmr_inputs(args)
    extra = {} if args.tyre_stiffness is None else {"stiffness_N_per_m": args.tyre_stiffness}
    if extra and args.friction_law != "tyre":
        raise InputError("--tyre-stiffness applies to --friction-law tyre only")
    result = climb(
        design, profile, mu, redistribute=not args.seed_law, law=args.friction_law, **extra
    )
    if args.json or args.output:
        emit(to_json(climb_to_dict(result)), args.output)
    else:
        sys.stdout.write("\n".join(_climb_lines(result)) + "\n")
    return 0 if result.climbs else 1


def _cmd_wmr_max_step(args: argparse.Namespace) -> int:
    from legforce.cli.wmr_step import cmd_wmr_max_step

    return cmd_wmr_max_step(args, _wmr_inputs)


def _cmd_wmr_optimize(args: argparse.Namespace) -> int:
    import csv
    import functools
    import io

    import yaml

    from legforce.core.io import to_json, write_atomic
    from legforce.wmr.climb import climb, climb_poses, climb_to_dict, drive_assumed
    from legforce.wmr.evaluate import default_bounds, design_from, evaluate_design
    from legforce.wmr.executors import make_executor
    from legforce.wmr.optimize import optimize
    from legforce.wmr.plots import plot_pareto, plot_pose_strip

    _check_optimize_counts(args)
    if args.confirm:  # a missing mujoco: one line before the search, not after it
        from legforce.wmr.simulate import import_mujoco

        import_mujoco()
    kind = _executor_kind(args)
    guard_folder(args.output, OPTIMIZE_FILES, args.robot, args.stair)
    base, profile, mu = _wmr_inputs(args)
    folder = Path(args.output)
    cases = _robust_cases_arg(args, base)
    evaluate = functools.partial(evaluate_design, base=base, cases=cases)
    with make_executor(kind, args.scheduler, args.workers) as executor:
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
            start_design={
                **{f"L{k}": base.L[k] for k in range(1, 13)},
                "theta_max": float(np.degrees(base.theta_max)),
            },
            aspiration=(0.0, 0.0, 0.0, 0.0),  # margins below 0 N: the robot slides back
        )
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
        "executor": kind,
        "drive": base.drive,
        "verdict_assumes": drive_assumed(base),
        "feasible": result.feasible_count,
        "pareto": pareto,
    }
    hint = None
    if not result.pareto:
        hint = _infeasible_hint(args, result.evaluations)
        doc["hint"] = hint
    if result.compromise is not None:
        best = design_from(result.compromise.x, base)
        check = climb(best, profile, mu)
        doc["compromise"] = {
            "x": result.compromise.x,
            "theta_max_deg": float(np.degrees(best.theta_max)),
            "climb": climb_to_dict(check, samples=False),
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
            "drive": best.drive,
        }
        write_atomic(folder / "compromise.yaml", yaml.safe_dump(spec, sort_keys=False))
        plot_pose_strip(best, profile, climb_poses(check), folder / "compromise_climb.png")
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
    if hint is not None:
        raise AnalysisError(hint)
    if args.confirm and result.compromise is not None:
        from legforce.cli.wmr_simulate import confirm_corners

        lines, rows, confirmed = confirm_corners(best, cases)
        doc["compromise"]["dynamic"] = rows  # type: ignore[index]
        write_atomic(folder / "pareto.json", to_json(doc))
        sys.stdout.write("compromise design:\n" + "\n".join(lines) + "\n")
        return 0 if confirmed else 1
    return 0


def _robust_cases_arg(args: argparse.Namespace, design):
    """The stairs of ``--risers`` (in R), ``--treads`` [m], ``--mus`` and ``--flight-steps``."""
    from legforce.wmr.climb import robust_cases

    risers, treads, mus = (
        usage_error(lambda text, b=bound: parse_list(text, b, MAX_SET_VALUES), option, text)
        for option, text, bound in (
            ("--risers", args.risers, RISER_R),
            ("--treads", args.treads, TREAD_M),
            ("--mus", args.mus, SET_MU),
        )
    )
    return robust_cases(design.R, risers, treads, mus, steps=args.flight_steps)


def _add_robust_set_options(p, risers: str, treads: str, mus: str, steps: int) -> None:
    for option, default, bound, text in (
        ("--risers", risers, RISER_R, "riser heights of the stair set, in wheel radii R"),
        ("--treads", treads, TREAD_M, "tread lengths of the stair set [m]"),
        ("--mus", mus, SET_MU, "friction coefficients of the stair set"),
    ):
        p.add_argument(
            option,
            type=list_type(bound, tuple(default.split(","))[:2], MAX_SET_VALUES),
            default=default,
            help=f"{text}: 1 to {MAX_SET_VALUES} comma-separated numbers, each {bound}",
        )
    p.add_argument(
        "--flight-steps",
        type=bounded_int(1, 10),
        default=steps,
        help="steps of each flight of the set",
    )


def _cmd_wmr_robust(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.wmr.climb import drive_assumed, objectives
    from legforce.wmr.design import load_wmr
    from legforce.wmr.march import march

    guard_output(args.output, args.robot)
    design = load_wmr(args.robot)
    cases = _robust_cases_arg(args, design)
    progress = cli_progress("legforce wmr robust", "stairs")
    rows = []
    for i, case in enumerate(cases):
        progress(i, len(cases))
        result = march(design, case.profile(), case.mu)
        failure = result.failure
        rows.append(
            {
                "riser_m": case.riser_m,
                "tread_m": case.tread_m,
                "mu": case.mu,
                "steps": case.steps,
                "climbs": result.climbs,
                "periodic_from_step": result.periodic_from_step,
                "failure": None if failure is None else f"{failure.kind}: {failure.detail}",
                "objectives_N": {
                    k: (v if np.isfinite(v) else None) for k, v in objectives(result).items()
                },
            }
        )
    progress(len(cases), len(cases))
    climbed = sum(r["climbs"] for r in rows)
    assumes = drive_assumed(design)
    confirmed, dynamic_lines, dynamic_rows = True, [], None
    if args.confirm:
        from legforce.cli.wmr_simulate import confirm_corners

        dynamic_lines, dynamic_rows, confirmed = confirm_corners(design, cases)
    if args.json or args.output:
        doc = {"design": design.name, "drive": design.drive, "verdict_assumes": assumes}
        if dynamic_rows is not None:
            doc["dynamic"] = dynamic_rows
        emit(to_json({**doc, "climbed": climbed, "stairs": rows}), args.output)
    else:
        lines = [
            f"design {design.name}: climbs {climbed} of {len(rows)} stairs",
            f"  assumes {assumes}",
            f"  {'riser [mm]':>10} {'tread [mm]':>10} {'mu [-]':>6} {'steps':>5}  "
            f"{'OF1 [N]':>8} {'OF2 [N]':>8} {'OF3 [N]':>8} {'OF4 [N]':>8}  verdict",
        ]
        for r in rows:
            of = " ".join(
                f"{v:>8.2f}" if v is not None else f"{'-':>8}" for v in r["objectives_N"].values()
            )
            verdict = "climbs" if r["climbs"] else f"FAILS {r['failure']}"
            lines.append(
                f"  {1e3 * r['riser_m']:>10.1f} {1e3 * r['tread_m']:>10.0f} {r['mu']:>6.2f} "
                f"{r['steps']:>5}  {of}  {verdict}"
            )
        sys.stdout.write("\n".join(lines + dynamic_lines) + "\n")
    return 0 if climbed == len(rows) and confirmed else 1


def _executor_kind(args: argparse.Namespace) -> str:
    """``--executor``, or ``dask`` when only ``--scheduler`` is given; refuses a scheduler for
    the process pool and ``--workers`` with a scheduler."""
    kind = args.executor or ("dask" if args.scheduler is not None else "process")
    if args.scheduler is not None and kind != "dask":
        raise UsageError(
            f"--scheduler {args.scheduler}: a Dask scheduler needs --executor dask, not {kind}"
        )
    if args.scheduler is not None and args.workers is not None:
        raise UsageError(
            f"--workers {args.workers} with --scheduler {args.scheduler}: the scheduler's "
            "cluster has its own workers; give one or the other"
        )
    return kind


def _infeasible_hint(args: argparse.Namespace, evaluations: int) -> str:
    """What to try when no evaluated design is feasible (one line)."""
    return (
        f"no feasible design among the {evaluations} evaluated (Pareto front empty, no "
        f"compromise): try a larger budget (--population, --generations; now {args.population} "
        f"and {args.generations}), another --seed (now {args.seed}), a start design closer to "
        f"feasibility (e.g. robots/stair_wmr_optimized.yaml) or a wider --spread (now "
        f"{args.spread:g})"
    )


def _cmd_wmr_simulate(args: argparse.Namespace) -> int:
    from legforce.cli.wmr_simulate import cmd_wmr_simulate

    return cmd_wmr_simulate(args, _wmr_inputs)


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
        type=THETA,
        metavar="START:STOP:STEP",
        help="progress angle [deg]: theta1 in states 1, 3-2 and 4, theta2 in states 7 and 10; "
        "not for 3-1, which has one configuration (no default: required by the other states)",
    )
    p.add_argument("--mu", type=MU, help=f"friction coefficient, {MU_TEXT} (default: the design's)")
    p.add_argument(
        "--plot", metavar="PNG", help="also plot forces and margin against theta1 (default: no)"
    )
    add_json_output(p, "JSON rows")
    p.set_defaults(func=_cmd_wmr_forces)

    for name, func, text in (
        (
            "climb",
            _cmd_wmr_climb,
            "drive the robot quasi-statically over the stair's steps onto the landing; the "
            "contact changes are found from the forces (exit 1 when it does not climb)",
        ),
        (
            "max-step",
            _cmd_wmr_max_step,
            "largest riser climbed with every lower riser climbed too (scan, then bisection)",
        ),
    ):
        p = wmr_sub.add_parser(name, help=text, description=text)
        p.add_argument("robot", help="stair-WMR design: shipped name (stair_wmr) or YAML path")
        p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
        p.add_argument(
            "--mu", type=MU, help=f"friction coefficient, {MU_TEXT} (default: the stair file's mu)"
        )
        if name in ("climb", "max-step"):
            p.add_argument(
                "--steps",
                type=bounded_int(1, 50),
                help="number of steps of the flight (default: the stair file's)",
            )
        if name == "max-step":
            from legforce.cli.wmr_step import add_dynamic_options

            add_dynamic_options(p)
        if name == "climb":
            p.add_argument(
                "--friction-law",
                choices=("seed", "drive", "tyre", "servo"),
                help="seed: the paper's (rear wheels at mu N), a torque-commanded robot's; "
                "drive: wheels turning at one speed, each one's friction opposing its slip, one "
                "rolling; tyre: the same drive through compliant tyres, several may roll; servo: "
                "speed-controlled motors of finite gain, several may roll (default: the design's "
                "drive's: torque -> seed, speed -> drive)",
            )
            p.add_argument(
                "--tyre-stiffness",
                type=TYRE_STIFFNESS,
                default=None,
                metavar="N_PER_M",
                help="the tyre law's tangential tyre stiffness k_t [N/m], in "
                f"[{TYRE_STIFFNESS_MIN:g}, {TYRE_STIFFNESS_MAX:g}] (default 3e4)",
            )
            p.add_argument(
                "--seed-law",
                action="store_true",
                help="keep the seed's friction law everywhere (no redistribution of the wheel "
                "torques where it would make a support or the stop pull)",
            )
        add_json_output(p)
        p.set_defaults(func=func)

    p = wmr_sub.add_parser(
        "optimize",
        help="multi-objective optimisation of the linkage (Pareto front of OF1..OF4)",
        description="Optimise L1..L12 and theta_max of the design over a set of stairs: "
        "maximise the worst-case OF1..OF4 under the constraint that the robot climbs every "
        "flight of the set (--risers x --treads x --mus, --flight-steps steps each; --stair "
        "is the stair the compromise is shown on). Evaluates --initial + 1 + weights x "
        f"population x (generations + 1) designs, at most {MAX_EVALUATIONS}.",
    )
    _add_robust_set_options(p, "2,2.5,3", "0.22,0.30", "0.6", 3)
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
    p.add_argument(
        "--seed",
        type=bounded_int(0, SEED_MAX),
        default=0,
        help=f"random seed, 0..{SEED_MAX} (reproducible)",
    )
    p.add_argument(
        "--initial",
        type=bounded_int(2, MAX_EVALUATIONS),
        help="initial Latin-hypercube sample, >= 2 (default: max(2 x population, 120))",
    )
    p.add_argument(
        "--workers",
        type=bounded_int(1, MAX_WORKERS),
        help=f"processes, 1..{MAX_WORKERS} (default: a process pool of all cores; a Dask "
        "LocalCluster of 2)",
    )
    p.add_argument(
        "--executor",
        choices=("process", "dask"),
        help="evaluate the designs in a local process pool or on Dask (dask.distributed; "
        "without --scheduler, a LocalCluster of --workers processes) (default: process, dask "
        "with --scheduler)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running Dask scheduler, e.g. tcp://host:8786 (implies --executor "
        "dask; its workers need legforce installed) (default: none)",
    )
    p.add_argument(
        "--confirm",
        action="store_true",
        help="simulate the compromise design up the set's corner flights in MuJoCo over the "
        "contact range (as wmr robust --confirm; several minutes); exit 1 unless it climbs "
        "every one at every setting",
    )
    p.set_defaults(func=_cmd_wmr_optimize)

    text = (
        "climb every flight of a set of stairs (the robust set: risers 2-3 R, treads "
        "0.22-0.30 m, mu 0.6-0.8 by default); exit 1 unless every one is climbed"
    )
    p = wmr_sub.add_parser("robust", help=text, description=text)
    p.add_argument("robot", help="stair-WMR design: shipped name (stair_wmr) or YAML path")
    _add_robust_set_options(p, "2,2.25,2.5,2.75,3", "0.22,0.26,0.30", "0.6,0.7,0.8", 3)
    p.add_argument(
        "--confirm",
        action="store_true",
        help="also simulate the set's corner flights in MuJoCo over the contact range (as wmr "
        "simulate --robust; up to 5 flights x 6 settings, several minutes); exit 1 unless every "
        "one climbs at every setting too",
    )
    add_json_output(p)
    p.set_defaults(func=_cmd_wmr_robust)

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
    p.add_argument("--mu", type=MU, help=f"friction coefficient, {MU_TEXT} (default: the design's)")
    p.add_argument(
        "--duration",
        type=finite_float(0.0, 3600.0),
        help="time limit [s], in (0, 3600) (default: 1.5 x the path at the rim speed + 10 s)",
    )
    p.add_argument(
        "--no-animation", action="store_true", help="skip the animation (GIF or PNG frames)"
    )
    p.add_argument(
        "--drive",
        choices=("speed", "torque"),
        default="speed",
        help="speed: every wheel at one rim speed (velocity actuators; the default, the seed's "
        "robot's); torque: torque motors following the march's wheel torques (seed law with "
        "redistribution, what a drive: torque verdict assumes) plus a weak speed loop",
    )
    p.add_argument(
        "--robust",
        action="store_true",
        help="also simulate over the contact range (solref time constants 0.02, 0.05, 0.1 s x "
        "impratio 1, 10; about 6 times the run) and write robust.json: climbs only if every "
        "setting climbs, each run with its chatter",
    )
    from legforce.cli.wmr_simulate import add_robust_options

    add_robust_options(p)
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="folder for simulate.json, contacts.csv, contacts.png, poses.png, animation.gif "
        "(and robust.json with --robust)",
    )
    p.set_defaults(func=_cmd_wmr_simulate)
