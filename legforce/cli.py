"""Command-line interface: ``legforce COMMAND ...`` (or ``python cli.py``, ``python -m legforce``).

Exit codes: 0 success; 1 the analysis says no (infeasible, unstable) or failed; 2 bad input.
Errors are one line on stderr, never a traceback. JSON goes to stdout, or atomically to ``-o``.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn, TextIO

import numpy as np

from legforce import __version__
from legforce.errors import InputError, LegforceError, LegforceWarning
from legforce.progress import terminal_progress

__all__ = ["main"]

log = logging.getLogger("legforce")

_METHODS = ("flexibility", "stiffness", "least-norm", "determinate", "qp")
_CONES = ("inner", "outer", "exact")
_OBJECTIVES = ("min-force", "min-friction", "closest")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _UsageError(InputError):
    pass


# -- argument helpers ----------------------------------------------------------------------------
def _floats(text: str, count: int, what: str) -> tuple[float, ...]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != count or not all(np.isfinite(values)):
        raise _UsageError(f"{what}: expected {count} comma-separated numbers, got {text!r}")
    return values


def _load_robot(arg: str):
    from legforce.description import load_yaml_text
    from legforce.robot.load import load_robot, robot_from_dict

    if arg == "-":
        return robot_from_dict(load_yaml_text(sys.stdin.read(), "<stdin>"), "<stdin>", Path.cwd())
    return load_robot(arg)


def _load_terrain(arg: str):
    from legforce.description import load_yaml_text
    from legforce.terrain.load import load_terrain, terrain_from_dict

    if arg == "-":
        return terrain_from_dict(load_yaml_text(sys.stdin.read(), "<stdin>"), "<stdin>", Path.cwd())
    return load_terrain(arg)


def _guard_output(path: str | None, *inputs: str) -> None:
    """Refuse to write an output over one of the user's input files."""
    if path is None or path == "-":
        return
    target = Path(path).resolve()
    for item in inputs:
        if item and item != "-" and Path(item).is_file() and Path(item).resolve() == target:
            raise _UsageError(f"-o {path}: refusing to overwrite the input file {item}")
    if target.is_dir():
        raise _UsageError(f"-o {path}: is a folder, expected a file name")


def _emit(text: str, output: str | None) -> None:
    from legforce.io import write_atomic

    if output is None or output == "-":
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        log.info("wrote %s", output)


# -- commands ------------------------------------------------------------------------------------
def _cmd_list(kind: str, args: argparse.Namespace) -> int:
    from legforce.description import load_yaml
    from legforce.library import data_dir, list_shipped

    rows = []
    for name in list_shipped(kind):
        try:
            data = load_yaml(data_dir(kind) / f"{name}.yaml")
            text = data.get("description", "") if isinstance(data, dict) else ""
            extra = data.get("kind", "") if isinstance(data, dict) else ""
        except InputError as exc:
            text, extra = f"(invalid: {exc})", ""
        rows.append({"name": name, "kind": extra, "description": text})
    if args.json:
        from legforce.io import to_json

        sys.stdout.write(to_json(rows))
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            sys.stdout.write(f"{r['name']:<{width}}  {r['kind']:<10}  {r['description']}\n")
    return 0


def _stance(args: argparse.Namespace):
    from legforce.placement import place

    robot = _load_robot(args.robot)
    surface = _load_terrain(args.terrain)
    support = [s.strip() for s in args.support.split(",") if s.strip()] if args.support else None
    at_xy = _floats(args.at, 2, "--at") if args.at else (0.0, 0.0)
    return place(
        robot,
        surface,
        support=support,
        at_xy=(at_xy[0], at_xy[1]),
        yaw_rad=float(np.radians(args.yaw)),
        base_height_m=args.base_height,
        keep_joints=args.keep_joints,
        joint_angles=_joint_angles(args.joints, robot) if args.joints else None,
    )


def _joint_angles(text: str, robot) -> dict[str, float]:
    """``NAME=DEG,NAME=DEG`` -> joint name -> angle [rad] (names checked against the robot)."""
    out = {}
    for item in text.split(","):
        name, _, value = item.partition("=")
        try:
            angle = float(value)
        except ValueError:
            raise _UsageError(f"--joints: expected NAME=DEG pairs, got {item!r}") from None
        robot.joint_q_index(name.strip())
        out[name.strip()] = float(np.radians(angle))
    return out


def _cmd_place(args: argparse.Namespace) -> int:
    from legforce.io import to_json

    _guard_output(args.output, args.robot, args.terrain)
    placement = _stance(args)
    if args.json or args.output:
        _emit(to_json(placement.to_dict()), args.output)
    else:
        sys.stdout.write(_placement_table(placement))
    return 0


def _solve_options(args: argparse.Namespace) -> dict[str, object]:
    from legforce.forces import QpOptions, parse_load
    from legforce.structure import TerrainCompliance

    options: dict[str, object] = {
        "qp": QpOptions(
            solver=args.solver, cone=args.cone, facets=args.facets, objective=args.objective
        ),
        "limit_torques": args.torque_limits,
    }
    if args.load_module and not args.load:
        raise _UsageError("--load-module: give the load with --load FX,FY,FZ@X,Y,Z")
    if args.load:
        options["load"] = dataclasses.replace(parse_load(args.load), module=args.load_module)
    if args.terrain_stiffness:
        k_n, k_t = _floats(args.terrain_stiffness, 2, "--terrain-stiffness")
        options["terrain_compliance"] = TerrainCompliance(k_n=k_n, k_t=k_t)
    return options


def _cmd_solve(args: argparse.Namespace) -> int:
    from legforce.forces import solve
    from legforce.io import to_json
    from legforce.report import solution_document

    _guard_output(args.output, args.robot, args.terrain)
    placement = _stance(args)
    solution = solve(placement, args.method, **_solve_options(args))  # type: ignore[arg-type]
    if args.json or args.output:
        _emit(to_json(solution_document(placement, solution)), args.output)
    else:
        sys.stdout.write(_solution_table(placement, solution))
    return 0


def _solution_table(placement, solution) -> str:
    lines = [
        f"robot {placement.robot.name} on terrain {placement.surface.name}: {solution.method}",
        f"weight {solution.load.weight_N:.3f} N, equilibrium residual "
        f"{solution.residual.relative:.2e} of the weight",
        "",
        f"{'foot':<6} {'Fx [N]':>9} {'Fy [N]':>9} {'Fz [N]':>9} {'N [N]':>9} {'T [N]':>8} "
        f"{'mu':>5} {'T/muN':>7} slip",
    ]
    for f in solution.feet:
        use = f"{f.friction_use:.3f}" if np.isfinite(f.friction_use) else "inf"
        lines.append(
            f"{f.name:<6} {f.force[0]:>9.3f} {f.force[1]:>9.3f} {f.force[2]:>9.3f} {f.N:>9.3f} "
            f"{f.T:>8.3f} {f.mu:>5.2f} {use:>7} {'YES' if f.slip else 'no'}"
        )
    rotations = solution.diagnostics.get("joint_rotations_rad", {})
    if rotations:  # compliant inter-module joints
        lines += ["", f"{'spring':<8} {'k [N m/rad]':>12} {'rotation [mrad]':>16} {'M [N m]':>9}"]
        for name, phi in rotations.items():
            k = placement.robot.joint_stiffness[name]
            lines.append(f"{name:<8} {k:>12.4g} {1e3 * phi:>16.4f} {k * phi:>9.4f}")
    return "\n".join(lines) + "\n"


def _cmd_compare(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.report import compare_methods, comparison_table

    comparison = compare_methods(_stance(args), **_solve_options(args))
    if args.json:
        doc = {m: s.to_dict() for m, s in comparison.solutions.items()}
        doc["not_applicable"] = comparison.failures  # type: ignore[assignment]
        sys.stdout.write(to_json(doc))
    else:
        sys.stdout.write(comparison_table(comparison))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from legforce.report import compare_methods, write_report

    folder = Path(args.output)
    for item in (args.robot, args.terrain):
        if item != "-" and Path(item).is_file() and Path(item).resolve().parent == folder.resolve():
            for name in ("report.md", "report.json", "forces.csv"):
                _guard_output(str(folder / name), item)
    comparison = compare_methods(_stance(args), **_solve_options(args))
    written = write_report(comparison, folder, args.method)
    for path in written:
        log.info("wrote %s", path)
    sys.stdout.write(f"wrote {len(written)} files to {folder}\n")
    return 0


def _placement_table(placement) -> str:
    p, R = placement.base_position, placement.base_rotation
    lines = [
        f"robot {placement.robot.name} on terrain {placement.surface.name} ({placement.mode})",
        f"base position [m]  {p[0]: .4f} {p[1]: .4f} {p[2]: .4f}",
        f"base z axis        {R[0, 2]: .4f} {R[1, 2]: .4f} {R[2, 2]: .4f}",
        f"residual [m]       {placement.residual_m:.3e}",
        "",
        f"{'foot':<6} {'support':<7} {'x [m]':>9} {'y [m]':>9} {'z [m]':>9} "
        f"{'normal':>24} {'mu':>5} {'distance [m]':>13}",
    ]
    for f in placement.feet:
        c = f.contact
        normal = " ".join(f"{v: .3f}" for v in c.normal)
        lines.append(
            f"{f.name:<6} {'yes' if f.support else 'no':<7} {f.position[0]:>9.4f} "
            f"{f.position[1]:>9.4f} {f.position[2]:>9.4f} {normal:>24} {f.mu:>5.2f} "
            f"{c.signed_distance:>13.2e}"
        )
    return "\n".join(lines) + "\n"


def _theta_range(text: str) -> np.ndarray:
    """``START:STOP:STEP`` in degrees (STOP included when on the grid) -> radians."""
    parts = text.split(":")
    try:
        start, stop, step = (float(v) for v in parts)
    except ValueError:
        raise _UsageError(f"--theta1: expected START:STOP:STEP in degrees, got {text!r}") from None
    if step <= 0 or stop < start or not all(np.isfinite([start, stop, step])):
        raise _UsageError(f"--theta1: need STEP > 0 and STOP >= START, got {text!r}")
    count = int(np.floor((stop - start) / step + 1e-9)) + 1
    return np.radians(start + step * np.arange(count))


def _cmd_wmr_forces(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.wmr.kinematics import STATES
    from legforce.wmr.kinetics import sweep_forces

    _guard_output(args.output, args.robot, args.stair)
    if args.state not in STATES:
        raise _UsageError(f"--state: unknown state {args.state!r} (defined: {', '.join(STATES)})")
    state = STATES[args.state]
    if state.progress is None and args.theta1 is not None:
        raise _UsageError(
            f"--theta1: state {state.name} has one configuration (the pin at its limit with "
            "three contacts); omit --theta1"
        )
    if state.progress is not None and args.theta1 is None:
        raise _UsageError(f"--theta1: state {state.name} needs a range START:STOP:STEP [deg]")
    design, profile = _wmr_inputs(args)
    if state.progress is None:
        from legforce.wmr.kinematics import solve_point_state
        from legforce.wmr.kinetics import state_forces

        rows = [state_forces(design, solve_point_state(design, profile, state), state).to_row()]
    else:
        rows = [r.to_row() for r in sweep_forces(design, profile, state, _theta_range(args.theta1))]
    if args.plot:
        from legforce.wmr.plots import plot_forces

        plot_forces(rows, args.plot, design, state.progress or "theta1")
    if args.json or args.output:
        _emit(to_json(rows), args.output)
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
            raise _UsageError(f"--mu: the friction coefficient must be > 0, got {args.mu}")
        design = design.replace(mu=args.mu)
    surface = _load_terrain(args.stair)
    profile = getattr(surface, "profile", None)
    if profile is None:
        raise _UsageError(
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

    _guard_output(args.output, args.robot, args.stair)
    design, profile = _wmr_inputs(args)
    check_stair(design, profile)
    result = climb(design, profile)
    if args.json or args.output:
        _emit(to_json(result.to_dict()), args.output)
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

    _guard_output(args.output, args.robot, args.stair)
    design, profile = _wmr_inputs(args)
    height, result = max_step(design, profile)
    doc = {
        "max_riser_height": height,
        "over_R": height / design.R,
        "climb": result.to_dict() if result else None,
    }
    if args.json or args.output:
        _emit(to_json(doc), args.output)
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

    base, profile = _wmr_inputs(args)
    folder = Path(args.output)
    if folder.exists() and not folder.is_dir():
        raise _UsageError(f"-o {args.output}: exists and is not a folder")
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
            progress=terminal_progress(),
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
        plot_pareto(
            np.array([p.objectives for p in result.pareto]), compromise, folder / "pareto.png"
        )
    climbs = bool(result.compromise and doc["compromise"]["climb"]["climbs"])  # type: ignore[index]
    sys.stdout.write(
        f"{result.evaluations} designs evaluated in {result.wall_time_s:.1f} s; Pareto front "
        f"{len(result.pareto)} designs; compromise "
        + (("climbs" if climbs else "does not climb") if result.compromise else "none")
        + f" the {profile.riser_height_m:.3f} m riser; wrote {folder}\n"
    )
    return 0


def _cmd_stability(args: argparse.Namespace) -> int:
    from legforce.forces import parse_load
    from legforce.io import to_json
    from legforce.stability import stance_stability

    _guard_output(args.output, args.robot, args.terrain)
    placement = _stance(args)
    report = stance_stability(placement, parse_load(args.load) if args.load else None)
    if args.json or args.output:
        _emit(to_json(report.to_dict()), args.output)
    else:
        lines = [
            f"robot {placement.robot.name} on {placement.surface.name}: "
            f"{'statically stable' if report.stable else 'NOT statically stable'}",
            f"support polygon: {', '.join(report.polygon_feet)}",
        ]
        for name, margin in report.margins.items():
            lines.append(
                f"  {name:<18} {margin.value:>12.5g} {margin.unit:<4} edge "
                f"{margin.critical_edge[0]}-{margin.critical_edge[1]}"
            )
        sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _cmd_overturn(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.overturn import overturn

    _guard_output(args.output, args.robot, args.terrain)
    result = overturn(_stance(args), args.step, args.speed, args.tilt_limit)
    if args.json or args.output:
        _emit(to_json(result.to_dict()), args.output)
    else:
        sys.stdout.write(
            f"overturning about {result.axis_feet[0]}-{result.axis_feet[1]}: "
            f"m {result.mass:.3f} kg, "
            f"I {result.inertia:.4g} kg m^2, AG {result.AG:.4f} m, alpha0 {result.alpha0:.4f} rad\n"
            f"swing {result.swing_time:.4f} s at {result.speed:g} m/s: tilt "
            f"{result.tilt_at_swing_end:.4f} rad (limit {result.tilt_limit:g} rad)\n"
            f"the tilt reaches the limit after {result.time_to_limit:.4f} s: walk at least "
            f"{result.min_speed:.3f} m/s to cross the unstable phase within it\n"
        )
    return 0


def _cmd_gait(args: argparse.Namespace) -> int:
    from legforce.gait import GaitParameters, analyse_gait, write_gait_report

    robot = _load_robot(args.robot)
    surface = _load_terrain(args.terrain)
    params = GaitParameters(
        step_length=args.step_length,
        step_height=args.step_height,
        duty=args.duty,
        speed=args.speed,
        body_height=args.base_height,
        instants=args.instants,
        cycles=args.steps,
        body_shift=args.body_shift,
        swing_tilt_rad=args.tilt,
        **({} if args.shift_margin is None else {"shift_margin_m": args.shift_margin}),
    )
    instants = analyse_gait(
        robot, surface, args.gait, params, args.method, progress=terminal_progress()
    )
    written = write_gait_report(instants, Path(args.output), robot)
    flagged = sum(bool(i.flags) for i in instants)
    sys.stdout.write(
        f"{len(instants)} instants, {flagged} flagged; "
        f"wrote {len(written)} files to {args.output}\n"
    )
    return 0


def _cmd_export_urdf(args: argparse.Namespace) -> int:
    from legforce.robot.urdf import export_urdf

    _guard_output(args.output, args.robot)
    robot = _load_robot(args.robot)
    _emit(export_urdf(robot), args.output)
    return 0


def _cmd_schema(args: argparse.Namespace) -> int:
    from legforce.io import to_json
    from legforce.schema import robot_schema, terrain_schema

    schema = robot_schema() if args.which == "robot" else terrain_schema()
    _emit(to_json(schema), args.output)
    return 0


# -- parser --------------------------------------------------------------------------------------
def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="legforce",
        description="Foot forces, placement and stability of walking robots on real terrain.",
    )
    parser.add_argument("--version", action="version", version=f"legforce {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    for kind, help_text in (
        ("robots", "list the shipped robots"),
        ("terrains", "list the shipped terrains"),
    ):
        p = sub.add_parser(kind, help=help_text, description=help_text)
        p.add_argument("--json", action="store_true", help="JSON on stdout")
        p.set_defaults(
            func=lambda a, k=("robots" if kind == "robots" else "terrain"): _cmd_list(k, a)
        )

    stance = _Parser(add_help=False)
    stance.add_argument("robot", help="shipped robot name or robot YAML path ('-' reads stdin)")
    stance.add_argument(
        "--terrain", required=True, help="shipped terrain name or terrain YAML path"
    )
    stance.add_argument(
        "--support", help="comma-separated support feet (default: all), e.g. LF,RF,LH"
    )
    stance.add_argument("--at", metavar="X,Y", help="where the support-feet centroid stands [m]")
    stance.add_argument(
        "--yaw", type=float, default=0.0, help="heading of the base [deg] (default 0)"
    )
    stance.add_argument("--base-height", type=float, help="base height above the mean foothold [m]")
    stance.add_argument(
        "--keep-joints", action="store_true", help="keep joint angles, solve base pose"
    )
    stance.add_argument(
        "--joints", metavar="NAME=DEG,...", help="joint angles overriding the stance [deg]"
    )

    forces = _Parser(add_help=False)
    forces.add_argument("--solver", default="osqp", help="QP backend (default osqp)")
    forces.add_argument(
        "--cone",
        choices=list(_CONES),
        default="inner",
        help="friction cone of the QP: inner (conservative) or outer pyramid, or exact",
    )
    forces.add_argument("--facets", type=int, default=8, help="facets of the friction pyramid")
    forces.add_argument(
        "--objective",
        choices=list(_OBJECTIVES),
        default="min-force",
        help="QP objective",
    )
    forces.add_argument(
        "--load", metavar="FX,FY,FZ@X,Y,Z", help="external force [N] at a point [m]"
    )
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
        metavar="KN,KT",
        help="terrain springs at every contact, normal and tangential [N/m]",
    )

    p = sub.add_parser(
        "place",
        parents=[stance],
        help="put a robot in a stance on a terrain",
        description="Place the robot's nominal stance on the terrain: footholds are the nominal "
        "feet projected vertically; the legs reach them by inverse kinematics (or, with "
        "--keep-joints, the joint angles are kept and the base pose is solved).",
    )
    p.add_argument("--json", action="store_true", help="JSON on stdout")
    p.add_argument("-o", "--output", help="write the JSON to this file (atomically)")
    p.set_defaults(func=_cmd_place)

    p = sub.add_parser(
        "solve",
        parents=[stance, forces],
        help="foot forces of a stance by one method",
        description="Place the stance, then distribute the load over the support feet.",
    )
    p.add_argument("--method", choices=list(_METHODS), default="flexibility", help="force method")
    p.add_argument("--json", action="store_true", help="JSON on stdout")
    p.add_argument("-o", "--output", help="write the JSON to this file (atomically)")
    p.set_defaults(func=_cmd_solve)

    p = sub.add_parser(
        "stability",
        parents=[stance],
        help="static stability margins (McGhee-Frank, longitudinal, energy, force angle)",
    )
    p.add_argument("--load", metavar="FX,FY,FZ@X,Y,Z", help="external force [N] at a point [m]")
    p.add_argument("--json", action="store_true", help="JSON on stdout")
    p.add_argument("-o", "--output", help="write the JSON to this file (atomically)")
    p.set_defaults(func=_cmd_stability)

    p = sub.add_parser(
        "overturn",
        parents=[stance],
        help="rotation about the support line when the centre of mass is outside (eqs. 10-13)",
    )
    p.add_argument("--step", type=float, default=0.2, help="step length [m] (default 0.2)")
    p.add_argument("--speed", type=float, default=3.63, help="forward speed [m/s] (default 3.63)")
    p.add_argument("--tilt-limit", type=float, default=0.174533, help="largest platform tilt [rad]")
    p.add_argument("--json", action="store_true", help="JSON on stdout")
    p.add_argument("-o", "--output", help="write the JSON to this file (atomically)")
    p.set_defaults(func=_cmd_overturn)

    p = sub.add_parser("gait", help="gait-cycle analysis: forces, margins, torques over time")
    p.add_argument("robot", help="shipped robot name or robot YAML path")
    p.add_argument("--terrain", required=True, help="shipped terrain name or terrain YAML path")
    p.add_argument(
        "--gait",
        required=True,
        help="tripod (hexapod), wave (hexapod, quadruped; with the body shift: the waved gait) "
        "or swinging (quadruped; tilts the platform and its load)",
    )
    p.add_argument("--steps", type=int, default=1, help="gait cycles (default 1)")
    p.add_argument("--instants", type=int, default=48, help="instants per cycle (default 48)")
    p.add_argument("--step-length", type=float, default=0.10, help="stride [m] (default 0.10)")
    p.add_argument("--step-height", type=float, default=0.04, help="swing height [m]")
    p.add_argument("--duty", type=float, help="duty factor (default: the gait's)")
    p.add_argument("--speed", type=float, default=0.05, help="body speed [m/s] (default 0.05)")
    p.add_argument("--base-height", type=float, help="body height above the footholds [m]")
    p.add_argument(
        "--body-shift",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="shift the body away from each leg before it lifts (the waved gait; default: on "
        "for the quadruped wave gait, off otherwise)",
    )
    p.add_argument(
        "--shift-margin",
        type=float,
        help="distance of the centre of mass inside the support polygon that the body shift or "
        "the swinging tilt aims at [m] (default 0.02, legforce's choice)",
    )
    p.add_argument(
        "--tilt",
        type=float,
        help="platform tilt of the swinging gait [rad] (default: the smallest that reaches the "
        "shift margin)",
    )
    p.add_argument("--method", choices=list(_METHODS), default="flexibility", help="force method")
    p.add_argument("-o", "--output", required=True, help="folder for gait.json, .csv and plots")
    p.set_defaults(func=_cmd_gait)

    p = sub.add_parser("compare", parents=[stance, forces], help="every force method side by side")
    p.add_argument("--json", action="store_true", help="JSON on stdout")
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser(
        "report",
        parents=[stance, forces],
        help="Markdown, JSON, CSV and plots of a stance's forces",
    )
    p.add_argument("--method", choices=list(_METHODS), default="flexibility", help="main method")
    p.add_argument("-o", "--output", required=True, help="folder to write the report into")
    p.set_defaults(func=_cmd_report)

    wmr = sub.add_parser("wmr", help="the stair-climbing wheeled robot of seed 000")
    wmr_sub = wmr.add_subparsers(dest="wmr_command", metavar="WMR_COMMAND", parser_class=_Parser)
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
        "not for 3-1, which has one configuration",
    )
    p.add_argument("--mu", type=float, help="override the design's friction coefficient")
    p.add_argument("--plot", metavar="PNG", help="also plot forces and margin against theta1")
    p.add_argument("--json", action="store_true", help="JSON rows on stdout")
    p.add_argument("-o", "--output", help="write the JSON rows to this file (atomically)")
    p.set_defaults(func=_cmd_wmr_forces)

    for name, func, text in (
        ("climb", _cmd_wmr_climb, "drive the robot over one step through the climbing states"),
        ("max-step", _cmd_wmr_max_step, "largest riser the design climbs (bisection), in R"),
    ):
        p = wmr_sub.add_parser(name, help=text, description=text)
        p.add_argument("robot", help="stair-WMR design: shipped name (stair_wmr) or YAML path")
        p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
        p.add_argument("--mu", type=float, help="override the design's friction coefficient")
        p.add_argument("--json", action="store_true", help="JSON on stdout")
        p.add_argument("-o", "--output", help="write the JSON to this file (atomically)")
        p.set_defaults(func=func)

    p = wmr_sub.add_parser(
        "optimize",
        help="multi-objective optimisation of the linkage (Pareto front of OF1..OF4)",
        description="Optimise L1..L12 of the design for the stair: maximise OF1..OF4 under the "
        "assembly and pin-limit constraints (theta_max from eq. 23).",
    )
    p.add_argument("robot", help="base stair-WMR design: shipped name or YAML path")
    p.add_argument("--stair", required=True, help="stairs terrain: shipped name or YAML path")
    p.add_argument(
        "-o", "--output", required=True, help="folder for pareto.json, .csv, .png, compromise.yaml"
    )
    p.add_argument("--weights", type=int, default=4, help="weight vectors (DE runs), default 4")
    p.add_argument("--population", type=int, default=8, help="DE population per run, default 8")
    p.add_argument("--generations", type=int, default=6, help="DE generations per run, default 6")
    p.add_argument(
        "--spread", type=float, default=0.35, help="bounds: base value +- spread (fraction)"
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (reproducible)")
    p.add_argument(
        "--initial", type=int, help="initial Latin-hypercube sample (default: automatic)"
    )
    p.add_argument("--workers", type=int, help="processes (default: a process pool of all cores)")
    p.set_defaults(func=_cmd_wmr_optimize)

    p = sub.add_parser("export-urdf", help="write the robot's model as URDF")
    p.add_argument("robot", help="shipped robot name or robot YAML path")
    p.add_argument("-o", "--output", required=True, help="URDF file to write ('-' for stdout)")
    p.set_defaults(func=_cmd_export_urdf)

    p = sub.add_parser("schema", help="JSON Schema of a description format")
    p.add_argument("which", choices=["robot", "terrain"])
    p.add_argument("-o", "--output", help="write to this file instead of stdout")
    p.set_defaults(func=_cmd_schema)
    return parser


def _configure_logging(verbose: bool) -> None:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("legforce: %(levelname)s: %(message)s"))
    root = logging.getLogger("legforce")
    root.handlers[:] = [handler]
    root.setLevel(logging.INFO if verbose else logging.WARNING)
    root.propagate = False


def _one_line_warning(command: str) -> Callable[..., None]:
    """``warnings.showwarning`` writing legforce's warnings as one stderr line, no source."""
    default = warnings.showwarning

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        if issubclass(category, LegforceWarning):
            sys.stderr.write(f"legforce {command}: warning: {message}\n")
        else:
            default(message, category, filename, lineno, file, line)

    return show


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 analysis says no, 2 bad input)."""
    parser = _parser()
    args = parser.parse_args(list(argv) if argv is not None else None)
    _configure_logging(args.verbose)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warning(args.command)
            return int(args.func(args))
    except InputError as exc:
        sys.stderr.write(f"legforce {args.command}: error: {exc}\n")
        return 2
    except LegforceError as exc:
        sys.stderr.write(f"legforce {args.command}: {exc}\n")
        return 1
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
